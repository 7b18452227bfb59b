#include "render/vtk/gpu_scene.h"

#include "core/error.h"
#include "render/vtk/exact_raycast_glsl.h"
#include "render/vtk/float_readback_pass.h"
#include "render/shade_table.h"

#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFloatArray.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOutputWindow.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderStepsPass.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkShaderProperty.h>
#include <vtkSmartPointer.h>
#include <vtkStringOutputWindow.h>
#include <vtkUniforms.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>

namespace hdrvr {

using vtkglsl::Block;
using vtkglsl::BlockInfo;
using vtkglsl::kBlocks;
using vtkglsl::Uniform;
using vtkglsl::uniformName;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub3(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// Library code never prints: VTK's messages go to a string, quoted in the Error when rendering fails.
vtkStringOutputWindow* vtkMessages() {
    static vtkSmartPointer<vtkStringOutputWindow> window = [] {
        auto w = vtkSmartPointer<vtkStringOutputWindow>::New();
        vtkOutputWindow::SetInstance(w);
        return w;
    }();
    return window;
}

// What the texture holds; a render re-uploads only when this changes.
struct Packed {
    std::array<int, 3> dims{0, 0, 0};  // texture dims
    std::array<int, kBlocks.size()> z{};  // first slice per block (kBlocks' order; 0 where absent)
    int zT = 0, nodes = 0;
    int shiftX = 0, shiftY = 0;   // table area addressing (hd_lin): 2^shiftX × 2^shiftY texels a slice
    int cellBase = 0, block = 8;  // macro cells: linear index of cell 0 in the table area
    std::array<int, 3> cells{1, 1, 1};
    int shadeBase = 0, shadeLevels = 0;  // shading table: linear index of its first node, its levels
    std::vector<float> data;
};

void fillBlock(Packed& p, int zoff, const Volume& v, const float* field) {
    const int nx = v.dims[0], ny = v.dims[1], nz = v.dims[2], TW = nx + 2, TH = ny + 2;
    for (int k = -1; k <= nz; ++k) {
        const int kk = std::clamp(k, 0, nz - 1);
        for (int j = -1; j <= ny; ++j) {
            const int jj = std::clamp(j, 0, ny - 1);
            float* row = &p.data[((size_t(zoff + k + 1) * TH) + size_t(j + 1)) * TW];
            const float* src = field + v.index(0, jj, kk);
            row[0] = src[0];
            std::memcpy(row + 1, src, sizeof(float) * size_t(nx));
            row[nx + 1] = src[nx - 1];
        }
    }
}

// `shade`: the shading table when shading (its value-field normals need the value field uploaded too).
Packed pack(const DerivedFields& fields, const RenderTables& t, bool context, bool skipping, const ShadeTable* shade) {
    using namespace vtkglsl;
    const Volume& v = fields.volume();
    Packed p;
    const int TW = v.dims[0] + 2, TH = v.dims[1] + 2, block = v.dims[2] + 2;
    // The field of each block this render needs (kBlocks' order), stacked from slice 0.
    std::array<const float*, kBlocks.size()> blockField{};
    std::vector<float> mask;
    blockField[size_t(Block::Operand)] = fields.field(t.operand).data.data();
    if (context) blockField[size_t(Block::Gradient)] = fields.field(Operand::Gradient).data.data();
    if (fields.hasPadding()) {
        mask.resize(v.voxelCount());
        for (size_t i = 0; i < mask.size(); ++i) mask[i] = fields.paddingMask()[i] ? 1.0f : 0.0f;
        blockField[size_t(Block::Padding)] = mask.data();
    }
    if (shade && t.operand != Operand::Value) blockField[size_t(Block::Value)] = fields.field(Operand::Value).data.data();
    int z = 0;
    for (const BlockInfo& b : kBlocks) {
        p.z[size_t(b.block)] = blockField[size_t(b.block)] ? z : 0;
        if (blockField[size_t(b.block)]) z += block;
    }
    p.zT = z;
    p.nodes = static_cast<int>(t.quantity.y.size());
    const MacroCells* mc = skipping ? &fields.macroCells(t.operand) : nullptr;
    const MacroCells* mcg = skipping && context ? &fields.macroCells(Operand::Gradient) : nullptr;
    p.cellBase = kRowCount * p.nodes;
    if (mc) {
        p.block = mc->block;
        p.cells = mc->cells;
    }
    p.shadeBase = p.cellBase + static_cast<int>(mc ? mc->max.size() : 0);
    p.shadeLevels = shade ? shade->nl : 0;
    const size_t tableValues = size_t(p.shadeBase) + (shade ? shade->m.size() : 0);
    while ((2 << p.shiftX) <= TW) ++p.shiftX;
    while ((2 << p.shiftY) <= TH) ++p.shiftY;
    const size_t tablePer = size_t(1) << (p.shiftX + p.shiftY);
    const int tableSlices = static_cast<int>((tableValues + tablePer - 1) / tablePer);
    p.dims = {TW, TH, z + tableSlices};
    const size_t per = size_t(TW) * TH;
    p.data.assign(per * size_t(p.dims[2]), 0.0f);
    for (const BlockInfo& b : kBlocks)
        if (blockField[size_t(b.block)]) fillBlock(p, p.z[size_t(b.block)], v, blockField[size_t(b.block)]);
    // The table area is filled linearly, then scattered to its texels (hd_lin).
    std::vector<float> area(tableValues, 0.0f);
    float* tab = area.data();
    const size_t n = size_t(p.nodes);
    auto row = [&](int r) { return tab + size_t(r) * n; };
    auto putIntegral = [&](int rq, const IntegralTable& it) {
        if (it.F.size() != n || it.q.size() != n) return;
        for (size_t i = 0; i < n; ++i) {
            const float hi = static_cast<float>(it.F[i]);
            row(rq)[i] = it.q[i];
            row(rq + 1)[i] = hi;
            row(rq + 2)[i] = static_cast<float>(it.F[i] - double(hi));
        }
    };
    std::copy(t.quantity.y.begin(), t.quantity.y.end(), row(kRowQ));
    putIntegral(kRowQ, t.quantity_integral);
    // The integral's integrand is the quantity itself; keep row kRowQ exactly t.quantity.
    std::copy(t.quantity.y.begin(), t.quantity.y.end(), row(kRowQ));
    if (t.chroma) {
        if (t.a_star.y.size() == n) std::copy(t.a_star.y.begin(), t.a_star.y.end(), row(kRowA));
        if (t.b_star.y.size() == n) std::copy(t.b_star.y.begin(), t.b_star.y.end(), row(kRowB));
        putIntegral(kRowQa, t.qa_integral);
        putIntegral(kRowQb, t.qb_integral);
    }
    if (context && t.context_quantity.y.size() == n)
        std::copy(t.context_quantity.y.begin(), t.context_quantity.y.end(), row(kRowContext));
    for (size_t i = 0; i < n; ++i) {
        const double x = t.quantity.x0 + double(i) * t.quantity.dx;
        row(kRowXHi)[i] = static_cast<float>(x);
        row(kRowXLo)[i] = static_cast<float>(x - double(static_cast<float>(x)));
    }
    if (shade && t.level.y.size() == n) std::copy(t.level.y.begin(), t.level.y.end(), row(kRowLevel));
    if (shade) std::copy(shade->m.begin(), shade->m.end(), tab + size_t(p.shadeBase));
    // Per macro cell: max operators its max, DVR/sum 1 where nothing is integrated (CpuRaycaster).
    if (mc) {
        float* cell = tab + size_t(p.cellBase);
        for (size_t c = 0; c < mc->max.size(); ++c) {
            if (t.kind == OperatorKind::Max) {
                cell[c] = mc->max[c];
            } else {
                bool empty = !t.anyNonzero(mc->min[c], mc->max[c]);
                if (empty && context) empty = !t.contextAnyNonzero(mcg->min[c], mcg->max[c]);
                cell[c] = empty ? 1.0f : 0.0f;
            }
        }
    }
    const size_t mx = (size_t(1) << p.shiftX) - 1, my = (size_t(1) << p.shiftY) - 1;
    for (size_t L = 0; L < area.size(); ++L) {
        const size_t x = L & mx, y = (L >> p.shiftX) & my, zz = size_t(p.zT) + (L >> (p.shiftX + p.shiftY));
        p.data[(zz * TH + y) * TW + x] = area[L];
    }
    return p;
}

// HD_KIND in the shader (exact_raycast_glsl.cpp): one march per operator kind.
int shaderKind(OperatorKind k) {
    switch (k) {
        case OperatorKind::Dvr: return 0;
        case OperatorKind::Sum: return 1;
        case OperatorKind::Max: return 2;
    }
    throw Error("vtk-gpu renderer: operator kind " + std::to_string(static_cast<int>(k)) + " has no shader march");
}

}  // namespace

std::string vtkMessagesSince(size_t offset) {
    const std::string all = vtkMessages()->GetOutput();
    return offset < all.size() ? all.substr(offset) : std::string();
}
size_t vtkMessagesSize() { return vtkMessages()->GetOutput().size(); }

bool filtersInFullPrecision(const std::string& glRenderer) {
    return glRenderer.find("llvmpipe") != std::string::npos || glRenderer.find("softpipe") != std::string::npos;
}

void applyLevelOfDetail(Camera& camera, RenderSettings& s, int factor) {
    if (factor <= 1) return;
    camera.width = std::max(1, camera.width / factor);
    camera.height = std::max(1, camera.height / factor);
    s.step_voxels = std::min(4.0, s.step_voxels * factor);
}

struct GpuScene::Impl {
    vtkNew<vtkRenderer> renderer;
    vtkNew<vtkVolume> volume;
    vtkNew<vtkGPUVolumeRayCastMapper> mapper;
    vtkNew<vtkVolumeProperty> property;
    vtkNew<vtkImageData> image;
    vtkNew<vtkFloatArray> scalars;
    vtkNew<vtkPiecewiseFunction> opacity;
    vtkNew<vtkColorTransferFunction> color;
    vtkNew<FloatReadbackPass> pass;
    vtkNew<vtkRenderStepsPass> steps;
    Packed packed;
    bool uploaded = false;
    // Set by setView for result().
    OperatorKind kind = OperatorKind::Dvr;
    bool chroma = false, mirror = false;
    int width = 0, height = 0;
    double step_mm = 0;

    explicit Impl(vtkRenderWindow* window) {
        vtkMessages();
        window->AddRenderer(renderer);
        renderer->SetBackground(0, 0, 0);
        renderer->SetBackgroundAlpha(0);
        pass->SetDelegatePass(steps);
        renderer->SetPass(pass);
        mapper->SetBlendModeToComposite();
        mapper->SetAutoAdjustSampleDistances(0);
        mapper->SetImageSampleDistance(1.0f);  // toolchain.md §3: ≠ 1 goes through an 8-bit target
        mapper->SetUseJittering(0);
        opacity->AddPoint(-1e30, 1.0);
        opacity->AddPoint(1e30, 1.0);
        color->AddRGBPoint(0, 1, 1, 1);
        property->SetScalarOpacity(opacity);
        property->SetColor(color);
        property->ShadeOff();
        property->SetInterpolationTypeToLinear();  // hd_sample's filtered fetch; tables use texelFetch
        volume->SetMapper(mapper);
        volume->SetProperty(property);
        scalars->SetNumberOfComponents(1);
        scalars->SetName("hdrvr");
        renderer->AddVolume(volume);
    }

    // The shader is specialised per operator and option by preprocessor defines (a uniform branch
    // costs its untaken side too on SIMD rasterisers such as llvmpipe); VTK rebuilds it on a change.
    std::string shaderDefines;
    void setShaderDefines(const std::string& defines) {
        if (defines == shaderDefines) return;
        shaderDefines = defines;
        vtkShaderProperty* sp = volume->GetShaderProperty();
        sp->ClearAllFragmentShaderReplacements();
        sp->AddFragmentShaderReplacement("//VTK::DepthPeeling::Dec", true,
                                         "//VTK::DepthPeeling::Dec\n" + defines + vtkglsl::layoutGlsl() + vtkglsl::kDeclarations, false);
        sp->AddFragmentShaderReplacement("//VTK::Shading::Init", true,
                                         std::string("//VTK::Shading::Init\n") + vtkglsl::kCastRay, false);
        sp->AddFragmentShaderReplacement("//VTK::RenderToImage::Exit", true,
                                         std::string("//VTK::RenderToImage::Exit\n") + vtkglsl::kWriteResult, false);
    }

    bool upload(Packed&& p, const Volume& v) {
        const bool sameShape = uploaded && p.dims == packed.dims;
        if (uploaded && sameShape && p.data == packed.data) return false;
        packed = std::move(p);
        scalars->SetArray(packed.data.data(), static_cast<vtkIdType>(packed.data.size()), 1);
        image->SetDimensions(packed.dims[0], packed.dims[1], packed.dims[2]);
        image->SetSpacing(v.spacing_mm[0], v.spacing_mm[1], v.spacing_mm[2]);
        image->SetOrigin(-v.spacing_mm[0], -v.spacing_mm[1], -v.spacing_mm[2]);
        image->GetPointData()->SetScalars(scalars);
        scalars->Modified();
        image->Modified();
        if (!uploaded) mapper->SetInputData(image);
        mapper->Modified();
        uploaded = true;
        return true;
    }
};

GpuScene::GpuScene(vtkRenderWindow* window) : impl_(std::make_unique<Impl>(window)) {}
GpuScene::~GpuScene() = default;
int GpuScene::width() const { return impl_->pass->width; }
int GpuScene::height() const { return impl_->pass->height; }

double GpuScene::upload(const DerivedFields& fields, const RenderTables& t, const RenderSettings& s, bool* changed) {
    const auto t0 = Clock::now();
    const bool isMax = t.kind == OperatorKind::Max;
    const bool context = t.context && !isMax;
    const bool shading = s.shading.enabled && !isMax;  // as CpuRaycaster: max operators are not shaded
    ShadeTable shade;
    if (shading) shade.build(t, s.shading.limit_jnd);
    const bool c = impl_->upload(pack(fields, t, context, s.empty_space_skipping, shading ? &shade : nullptr), fields.volume());
    if (changed) *changed = c;
    return secondsSince(t0);
}

void GpuScene::setView(const DerivedFields& fields, const RenderTables& t, const Camera& camera,
                       const RenderSettings& s, bool hardwareTrilinear) {
    const Volume& vol = fields.volume();
    const CameraRig rig(camera, vol);  // validates the camera (InputError)
    const bool isMax = t.kind == OperatorKind::Max;
    const bool context = t.context && !isMax;
    const bool preint = s.preintegrate && !isMax && !context;
    const bool chroma = t.chroma;
    const bool shading = s.shading.enabled && !isMax;  // as CpuRaycaster: max operators are not shaded
    // Camera, in the volume's own frame (mm along its axes, voxel (0,0,0) at the origin): rigid, so VTK's
    // projection is the CPU's. The shader takes the rays in voxel coordinates.
    auto local = [&](const Vec3& p) {
        const Vec3 r = sub3(p, vol.origin_mm);
        return Vec3{dot3(r, vol.axis[0]), dot3(r, vol.axis[1]), dot3(r, vol.axis[2])};
    };
    auto localDir = [&](const Vec3& d) { return Vec3{dot3(d, vol.axis[0]), dot3(d, vol.axis[1]), dot3(d, vol.axis[2])}; };
    auto toVox = [&](const Vec3& l) {
        return std::array<float, 3>{float(l[0] / vol.spacing_mm[0]), float(l[1] / vol.spacing_mm[1]),
                                    float(l[2] / vol.spacing_mm[2])};
    };
    const double W = camera.width, H = camera.height, aspect = W / H;
    const double xRight = 0.5 * W * (1.0 + 1.0 / aspect);  // u = 1
    const Ray centreRay = rig.ray(0.5 * W, 0.5 * H), rightRay = rig.ray(xRight, 0.5 * H), upRay = rig.ray(0.5 * W, 0.0);
    const bool persp = camera.projection == Camera::Projection::Perspective;
    const Vec3 F = centreRay.dir;
    Vec3 Rs, Us;
    double tanHalf = 0;
    if (persp) {
        for (int d = 0; d < 3; ++d) {
            Rs[d] = rightRay.dir[d] / dot3(rightRay.dir, F) - F[d];
            Us[d] = upRay.dir[d] / dot3(upRay.dir, F) - F[d];
        }
        tanHalf = std::sqrt(dot3(Us, Us));
    } else {
        Rs = sub3(rightRay.origin, centreRay.origin);
        Us = sub3(upRay.origin, centreRay.origin);
    }
    const double upLen = std::sqrt(dot3(Us, Us));
    const Vec3 up{Us[0] / upLen, Us[1] / upLen, Us[2] / upLen};
    vtkCamera* cam = impl_->renderer->GetActiveCamera();
    const Vec3 eyeL = local(centreRay.origin), centreL = local(volumeCentre(vol)), upL = localDir(up);
    cam->SetPosition(eyeL[0], eyeL[1], eyeL[2]);
    cam->SetFocalPoint(centreL[0], centreL[1], centreL[2]);
    cam->SetViewUp(upL[0], upL[1], upL[2]);
    if (persp) {
        cam->ParallelProjectionOff();
        cam->SetViewAngle(2.0 * std::atan(tanHalf) * 180.0 / std::numbers::pi);
    } else {
        cam->ParallelProjectionOn();
        cam->SetParallelScale(upLen);
    }
    impl_->renderer->ResetCameraClippingRange();

    const double minSpacing = std::min({vol.spacing_mm[0], vol.spacing_mm[1], vol.spacing_mm[2]});
    const double h = s.step_voxels * minSpacing;
    vtkUniforms* u = impl_->volume->GetShaderProperty()->GetFragmentCustomUniforms();
    // The rays relative to the volume's centre C (exact_raycast_glsl.cpp, "Precision"): the eye is at
    // C − D·F (CameraRig), D in mm.
    const Vec3 eyeToCentre = sub3(centreL, eyeL);
    const double D = std::sqrt(dot3(eyeToCentre, eyeToCentre));
    const auto Fv = toVox(localDir(F)), Rv = toVox(localDir(Rs)), Uv = toVox(localDir(Us));
    const float dims[3] = {float(vol.dims[0]), float(vol.dims[1]), float(vol.dims[2])};
    const float centre[3] = {0.5f * float(vol.dims[0] - 1), 0.5f * float(vol.dims[1] - 1), 0.5f * float(vol.dims[2] - 1)};
    const float spacing[3] = {float(vol.spacing_mm[0]), float(vol.spacing_mm[1]), float(vol.spacing_mm[2])};
    const float size[2] = {float(W), float(H)};
    u->SetUniform3f(uniformName(Uniform::C), centre);
    u->SetUniformf(uniformName(Uniform::D), float(D));
    u->SetUniform3f(uniformName(Uniform::Spacing), spacing);
    u->SetUniform3f(uniformName(Uniform::F), Fv.data());
    u->SetUniform3f(uniformName(Uniform::R), Rv.data());
    u->SetUniform3f(uniformName(Uniform::U), Uv.data());
    u->SetUniform3f(uniformName(Uniform::Dims), dims);
    u->SetUniform2f(uniformName(Uniform::Size), size);
    u->SetUniformf(uniformName(Uniform::TanHalf), float(tanHalf));
    u->SetUniformi(uniformName(Uniform::Persp), persp ? 1 : 0);
    const auto& ax = vol.axis;
    const double det = ax[0][0] * (ax[1][1] * ax[2][2] - ax[1][2] * ax[2][1]) -
                       ax[0][1] * (ax[1][0] * ax[2][2] - ax[1][2] * ax[2][0]) +
                       ax[0][2] * (ax[1][0] * ax[2][1] - ax[1][1] * ax[2][0]);
    const bool mirror = det < 0;
    u->SetUniformi(uniformName(Uniform::Mirror), mirror ? 1 : 0);
    impl_->setShaderDefines("#define HD_KIND " + std::to_string(shaderKind(t.kind)) +
                            "\n#define HD_PREINT " + std::to_string(preint ? 1 : 0) +
                            "\n#define HD_CHROMA " + std::to_string(chroma ? 1 : 0) +
                            "\n#define HD_CONTEXT " + std::to_string(context ? 1 : 0) +
                            "\n#define HD_PADDING " + std::to_string(fields.hasPadding() ? 1 : 0) +
                            "\n#define HD_SKIP " + std::to_string(s.empty_space_skipping ? 1 : 0) +
                            "\n#define HD_SPLIT " + std::to_string(s.split_at_cells ? 1 : 0) +
                            "\n#define HD_SHADE " + std::to_string(shading ? 1 : 0) +
                            "\n#define HD_HW_TRILINEAR " + std::to_string(hardwareTrilinear ? 1 : 0) + "\n");
    u->SetUniformi(uniformName(Uniform::N), impl_->packed.nodes);
    u->SetUniformi(uniformName(Uniform::ShiftX), impl_->packed.shiftX);
    u->SetUniformi(uniformName(Uniform::ShiftXY), impl_->packed.shiftX + impl_->packed.shiftY);
    u->SetUniformi(uniformName(Uniform::MaskX), (1 << impl_->packed.shiftX) - 1);
    u->SetUniformi(uniformName(Uniform::MaskY), (1 << impl_->packed.shiftY) - 1);
    for (const BlockInfo& b : kBlocks)
        if (b.first != Uniform::Count) u->SetUniformi(uniformName(b.first), impl_->packed.z[static_cast<size_t>(b.block)]);
    u->SetUniformi(uniformName(Uniform::ZT), impl_->packed.zT);
    u->SetUniformi(uniformName(Uniform::ShadeBase), impl_->packed.shadeBase);
    u->SetUniformi(uniformName(Uniform::ShadeNl), impl_->packed.shadeLevels);
    u->SetUniformf(uniformName(Uniform::Ambient), float(s.shading.ambient));
    u->SetUniformf(uniformName(Uniform::Diffuse), float(s.shading.diffuse));
    u->SetUniformf(uniformName(Uniform::Specular), float(s.shading.specular));
    u->SetUniformf(uniformName(Uniform::Shininess), float(s.shading.shininess));
    const float texDims[3] = {float(impl_->packed.dims[0]), float(impl_->packed.dims[1]), float(impl_->packed.dims[2])};
    const float cells[3] = {float(impl_->packed.cells[0]), float(impl_->packed.cells[1]), float(impl_->packed.cells[2])};
    u->SetUniform3f(uniformName(Uniform::TexDims), texDims);
    u->SetUniform3f(uniformName(Uniform::Cells), cells);
    u->SetUniformi(uniformName(Uniform::Block), impl_->packed.block);
    u->SetUniformi(uniformName(Uniform::CellBase), impl_->packed.cellBase);
    u->SetUniformf(uniformName(Uniform::H), float(h));
    u->SetUniformf(uniformName(Uniform::Eps), float(s.early_termination));
    u->SetUniformf(uniformName(Uniform::X0), float(t.quantity.x0));
    u->SetUniformf(uniformName(Uniform::Dx), float(t.quantity.dx));
    u->SetUniformf(uniformName(Uniform::GX0), float(context ? t.context_quantity.x0 : 0.0));
    u->SetUniformf(uniformName(Uniform::GDx), float(context ? t.context_quantity.dx : 1.0));
    // Cuts in the shader's frame: with x = origin + Σ_d p_d·spacing_d·axis_d (p the voxel index) and
    // p = C + q, n·x ≥ off is m·q ≥ off − n·origin − m·C, m_d = spacing_d·(n·axis_d); scaled to
    // |m| = 1 (in double here, so the float uniforms carry numbers of the volume's size).
    const std::vector<HalfSpace> cuts = cutHalfSpaces(s.cuts, rig.forward());
    float planes[kMaxCutHalfSpaces][4] = {};
    for (size_t i = 0; i < cuts.size(); ++i) {
        Vec3 m;
        for (int d = 0; d < 3; ++d) m[d] = vol.spacing_mm[d] * dot3(cuts[i].normal, vol.axis[d]);
        const Vec3 C{0.5 * (vol.dims[0] - 1), 0.5 * (vol.dims[1] - 1), 0.5 * (vol.dims[2] - 1)};
        const double len = std::sqrt(dot3(m, m)), w = cuts[i].offset - dot3(cuts[i].normal, vol.origin_mm) - dot3(m, C);
        for (int d = 0; d < 3; ++d) planes[i][d] = float(m[d] / len);
        planes[i][3] = float(w / len);
    }
    u->SetUniformi(uniformName(Uniform::CutCount), int(cuts.size()));
    u->SetUniform4fv(uniformName(Uniform::CutPlanes), kMaxCutHalfSpaces, planes);
    impl_->mapper->SetSampleDistance(static_cast<float>(h));
    impl_->kind = t.kind;
    impl_->chroma = chroma;
    impl_->mirror = mirror;
    impl_->width = camera.width;
    impl_->height = camera.height;
    impl_->step_mm = h;
    impl_->pass->pixels.clear();
}

RenderResult GpuScene::result(const RenderTables& t, size_t messagesFrom) const {
    const auto& px = impl_->pass->pixels;
    const auto& counts = impl_->pass->pixels1;
    const int pw = impl_->pass->width, ph = impl_->pass->height;
    const int Wi = impl_->width, Hi = impl_->height;
    if (pw != Wi || ph != Hi || px.size() != size_t(pw) * ph * 4 || counts.size() != px.size())
        throw Error("vtk-gpu renderer: read back " + std::to_string(pw) + "x" + std::to_string(ph) +
                    " pixels, expected " + std::to_string(Wi) + "x" + std::to_string(Hi) +
                    "; VTK said: " + vtkMessagesSince(messagesFrom));
    size_t fragments = 0;
    for (size_t i = 3; i < px.size(); i += 4) fragments += px[i] > 0.5f;
    if (fragments == 0)
        throw Error("vtk-gpu renderer: no fragment ran the ray-casting shader (shader or context failure); VTK said: " +
                    vtkMessagesSince(messagesFrom));
    const bool isSum = impl_->kind == OperatorKind::Sum, isMax = impl_->kind == OperatorKind::Max;
    const bool chroma = impl_->chroma, mirror = impl_->mirror;

    // Assemble the result exactly as CpuRaycaster does after its loop.
    RenderResult out = blankResult(Wi, Hi, t, impl_->step_mm);
    std::vector<double> sumAcc(isSum ? size_t(Wi) * Hi : 0, 0.0);
    // Samples: counted per ray in the shader as CpuRaycaster counts them (one per piece of a step, one
    // more per kink sample of max; skipped: the steps macro-cell skipping jumps), read back from the
    // second target. Exact integers in float up to 2^24 per ray.
    for (size_t i = 0; i < counts.size(); i += 4) {
        out.samples += static_cast<std::uint64_t>(counts[i]);
        out.skipped_samples += static_cast<std::uint64_t>(counts[i + 1]);
    }
    const double LA = t.above_black_cd_m2;
    for (int y = 0; y < Hi; ++y) {
        for (int x = 0; x < Wi; ++x) {
            const int xr = mirror ? Wi - 1 - x : x;
            const float* p = &px[(size_t(Hi - 1 - y) * Wi + xr) * 4];  // GL rows run upwards
            const size_t pix = size_t(y) * Wi + x;
            switch (impl_->kind) {
                case OperatorKind::Dvr: out.luminance.data[pix] = static_cast<float>(t.black_cd_m2 + LA * double(p[0])); break;
                case OperatorKind::Sum: sumAcc[pix] = p[0]; break;
                case OperatorKind::Max:
                    if (p[1] > 0.5f) {
                        out.hit[pix] = 1;
                        out.projected.data[pix] = p[0];
                        out.luminance.data[pix] = static_cast<float>(t.luminanceAtLevel(t.level_tf(p[0])));
                        if (chroma) {
                            out.a_star.data[pix] = static_cast<float>(t.a_star.at(p[0]));
                            out.b_star.data[pix] = static_cast<float>(t.b_star.at(p[0]));
                        }
                    }
                    break;
            }
            if (chroma && !isMax) {
                out.a_star.data[pix] = p[1];
                out.b_star.data[pix] = p[2];
            }
        }
    }
    if (isSum) sumToLuminance(sumAcc, t, out);
    return out;
}

}  // namespace hdrvr
