#include "render/vtk/vtk_raycaster.h"

#include "core/error.h"

#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFixedPointVolumeRayCastMapper.h>
#include <vtkFloatArray.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <numbers>

namespace hdrvr {

bool vtkDisplayAvailable() {
    const char* d = std::getenv("DISPLAY");
    return d != nullptr && *d != 0;
}

std::string VtkRaycaster::name() const {
    return mapper_ == Mapper::FixedPointCpu ? "vtkFixedPointVolumeRayCastMapper" : "vtkGPUVolumeRayCastMapper";
}

RenderResult VtkRaycaster::render(const DerivedFields& fields, const RenderTables& t, const Camera& camera,
                                  const RenderSettings& settings) {
    if (!vtkDisplayAvailable()) throw Error("VTK peers need an X display: run under xvfb-run -a");
    if (t.kind == OperatorKind::Sum) throw Error("VTK peers: sum operators are not offered (VTK's ADDITIVE clamps at 1)");
    const Volume& vol = fields.volume();
    const Field& f = fields.field(t.operand);

    // Local frame: mm along the volume's own axes, voxel (0,0,0) at the origin.
    vtkNew<vtkImageData> image;
    image->SetDimensions(vol.dims[0], vol.dims[1], vol.dims[2]);
    image->SetSpacing(vol.spacing_mm[0], vol.spacing_mm[1], vol.spacing_mm[2]);
    image->SetOrigin(0, 0, 0);
    // VTK's frame is right-handed: a left-handed volume (e.g. slices stacked inferior) is handed over
    // with its slices reversed and its stacking axis negated, so the geometry is the same.
    std::array<Vec3, 3> axis{vol.axis[0], vol.axis[1], vol.axis[2]};
    Vec3 origin = vol.origin_mm;
    const Vec3& a0 = axis[0];
    const Vec3& a1 = axis[1];
    const double det = a0[0] * (a1[1] * axis[2][2] - a1[2] * axis[2][1]) - a0[1] * (a1[0] * axis[2][2] - a1[2] * axis[2][0]) +
                       a0[2] * (a1[0] * axis[2][1] - a1[1] * axis[2][0]);
    const bool flip = det < 0;
    if (flip) {
        for (int e = 0; e < 3; ++e) {
            origin[e] += axis[2][e] * vol.spacing_mm[2] * (vol.dims[2] - 1);
            axis[2][e] = -axis[2][e];
        }
    }
    vtkNew<vtkFloatArray> scalars;
    scalars->SetNumberOfComponents(1);
    scalars->SetNumberOfTuples(static_cast<vtkIdType>(f.data.size()));
    const size_t sliceSize = size_t(vol.dims[0]) * vol.dims[1];
    for (int k = 0; k < vol.dims[2]; ++k) {
        const int src = flip ? vol.dims[2] - 1 - k : k;
        std::copy(f.data.begin() + std::ptrdiff_t(src * sliceSize), f.data.begin() + std::ptrdiff_t((src + 1) * sliceSize),
                  scalars->GetPointer(0) + std::ptrdiff_t(k * sliceSize));
    }
    image->GetPointData()->SetScalars(scalars);

    vtkNew<vtkPiecewiseFunction> opacity;
    vtkNew<vtkColorTransferFunction> colour;
    const size_t n = t.quantity.y.size();
    const size_t stride = std::max<size_t>(1, n / 1024);
    for (size_t i = 0; i < n; i += stride) {
        const double x = t.quantity.x0 + t.quantity.dx * double(i);
        if (t.kind == OperatorKind::Dvr) {
            opacity->AddPoint(x, -std::expm1(-double(t.quantity.y[i]) * 1.0));
        } else {
            const double c = (double(t.quantity.y[i]) - t.black_cd_m2) / t.above_black_cd_m2;
            colour->AddRGBPoint(x, c, c, c);
        }
    }
    if (t.kind == OperatorKind::Dvr) {
        colour->AddRGBPoint(t.quantity.x0, 1, 1, 1);
        colour->AddRGBPoint(t.quantity.x0 + t.quantity.dx * double(n - 1), 1, 1, 1);
    } else {
        opacity->AddPoint(t.quantity.x0, 1.0);
        opacity->AddPoint(t.quantity.x0 + t.quantity.dx * double(n - 1), 1.0);
    }
    vtkNew<vtkVolumeProperty> prop;
    prop->SetScalarOpacity(opacity);
    prop->SetColor(colour);
    prop->SetInterpolationTypeToLinear();
    prop->ShadeOff();
    prop->SetScalarOpacityUnitDistance(1.0);

    const double minSpacing = std::min({vol.spacing_mm[0], vol.spacing_mm[1], vol.spacing_mm[2]});
    const double step = settings.step_voxels * minSpacing;
    vtkSmartPointer<vtkVolumeMapper> mapper;
    if (mapper_ == Mapper::FixedPointCpu) {
        auto m = vtkSmartPointer<vtkFixedPointVolumeRayCastMapper>::New();
        m->SetSampleDistance(static_cast<float>(step));
        m->SetInteractiveSampleDistance(static_cast<float>(step));
        m->AutoAdjustSampleDistancesOff();
        m->SetImageSampleDistance(1.0f);
        m->LockSampleDistanceToInputSpacingOff();
        m->SetNumberOfThreads(2);
        mapper = m;
    } else {
        auto m = vtkSmartPointer<vtkGPUVolumeRayCastMapper>::New();
        m->SetSampleDistance(static_cast<float>(step));
        m->AutoAdjustSampleDistancesOff();
        m->SetImageSampleDistance(1.0f);
        m->LockSampleDistanceToInputSpacingOff();
        mapper = m;
    }
    mapper->SetInputData(image);
    switch (t.kind) {
        case OperatorKind::Dvr: mapper->SetBlendModeToComposite(); break;
        case OperatorKind::Max: mapper->SetBlendModeToMaximumIntensity(); break;
        case OperatorKind::Sum: throw Error("VTK peers: sum operators are not offered (VTK's ADDITIVE clamps at 1)");
    }
    vtkNew<vtkVolume> volume;
    volume->SetMapper(mapper);
    volume->SetProperty(prop);

    vtkNew<vtkRenderer> ren;
    ren->AddVolume(volume);
    ren->SetBackground(0, 0, 0);
    vtkNew<vtkRenderWindow> win;
    win->SetOffScreenRendering(1);
    win->SetSize(camera.width, camera.height);
    win->AddRenderer(ren);

    // The same camera as CameraRig, in the local frame.
    const CameraRig rig(camera, vol);
    auto toLocal = [&](const Vec3& p, bool point) {
        Vec3 r{};
        const Vec3 d = point ? Vec3{p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]} : p;
        for (int a = 0; a < 3; ++a) r[a] = d[0] * axis[a][0] + d[1] * axis[a][1] + d[2] * axis[a][2];
        return r;
    };
    const Ray centreRay = rig.ray(camera.width * 0.5, camera.height * 0.5);
    const Ray upRay = rig.ray(camera.width * 0.5, 0.0);
    const Vec3 c = toLocal(volumeCentre(vol), true);
    const Vec3 fwd = toLocal(rig.forward(), false);
    vtkCamera* cam = ren->GetActiveCamera();
    const double radius = volumeRadius(vol);
    if (camera.projection == Camera::Projection::Orthographic) {
        cam->ParallelProjectionOn();
        cam->SetParallelScale(radius / camera.zoom);
        cam->SetPosition(c[0] - fwd[0] * 2 * radius, c[1] - fwd[1] * 2 * radius, c[2] - fwd[2] * 2 * radius);
        const Vec3 o = toLocal(upRay.origin, true), oc = toLocal(centreRay.origin, true);
        cam->SetViewUp(o[0] - oc[0], o[1] - oc[1], o[2] - oc[2]);
    } else {
        const Vec3 eye = toLocal(centreRay.origin, true);
        cam->ParallelProjectionOff();
        cam->SetPosition(eye[0], eye[1], eye[2]);
        cam->SetViewAngle(2 * std::atan(std::tan(camera.fov_deg * std::numbers::pi / 360) / camera.zoom) * 180 / std::numbers::pi);
        const Vec3 u = toLocal(upRay.dir, false);
        cam->SetViewUp(u[0] - fwd[0], u[1] - fwd[1], u[2] - fwd[2]);
    }
    cam->SetFocalPoint(c[0], c[1], c[2]);
    cam->OrthogonalizeViewUp();
    ren->ResetCameraClippingRange();

    // The first frame (upload, conversion to VTK's internal types) is reported apart; wall and CPU
    // time are taken over the frames after it, as for our renderer.
    std::vector<double> times;
    std::clock_t cpu0 = std::clock();
    for (int i = 0; i < std::max(2, frames_ + 1); ++i) {
        if (i == 1) cpu0 = std::clock();
        volume->Modified();
        const auto a = std::chrono::steady_clock::now();
        win->Render();
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    }
    const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC / double(times.size() - 1);
    first_ = times.front();
    std::vector<double> rest(times.begin() + 1, times.end());
    std::nth_element(rest.begin(), rest.begin() + rest.size() / 2, rest.end());

    RenderResult out;
    out.seconds = rest[rest.size() / 2];
    out.cpu_seconds = cpu;
    out.step_mm = step;
    out.luminance = Image(camera.width, camera.height, 1, static_cast<float>(t.black_cd_m2));
    vtkNew<vtkFloatArray> px;
    win->GetRGBAPixelData(0, 0, camera.width - 1, camera.height - 1, 0, px);
    for (int y = 0; y < camera.height; ++y)
        for (int x = 0; x < camera.width; ++x) {
            const float r = px->GetValue(4 * (static_cast<vtkIdType>(camera.height - 1 - y) * camera.width + x));
            out.luminance.at(x, y) = static_cast<float>(t.black_cd_m2 + t.above_black_cd_m2 * std::clamp(double(r), 0.0, 1.0));
        }
    return out;
}

}  // namespace hdrvr
