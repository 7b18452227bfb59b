#include "render/vtk/vtk_renderer.h"

#include "core/error.h"
#include "render/vtk/gpu_scene.h"

#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtk_glew.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>

namespace hdrvr {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Image upsample(const Image& small, int W, int H, int f) {
    Image out(W, H, 1, 0.0f);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            out.at(x, y) = small.at(std::min(x / f, small.width - 1), std::min(y / f, small.height - 1));
    return out;
}

}  // namespace

struct VtkGpuRenderer::Impl {
    vtkNew<vtkRenderWindow> window;
    GpuScene scene{window};
    std::string glRenderer;

    Impl() {
        window->SetOffScreenRendering(1);
        window->SetMultiSamples(0);
        window->SetAlphaBitPlanes(1);
    }
};

namespace {
// VTK aborts the process (SIGABRT, "bad X server connection") without a display: refuse first.
void requireDisplay() {
    const char* d = std::getenv("DISPLAY");
    if (!d || !*d)
        throw Error("vtk-gpu renderer: no X display (DISPLAY is not set); run under an X server, e.g. xvfb-run -a");
}
}  // namespace

VtkGpuRenderer::VtkGpuRenderer() : impl_((requireDisplay(), std::make_unique<Impl>())) {}
VtkGpuRenderer::~VtkGpuRenderer() = default;

void VtkGpuRenderer::setInteracting(bool interacting, int factor) {
    interacting_ = interacting;
    lodFactor_ = std::clamp(factor, 1, 16);
}

std::string VtkGpuRenderer::glRenderer() const { return impl_->glRenderer; }

RenderResult VtkGpuRenderer::render(const DerivedFields& fields, const RenderTables& t, const Camera& cameraIn,
                                    const RenderSettings& sIn) {
    RenderSettings s = sIn;
    checkRenderSettings(s, cameraIn, fields.volume());
    auto checkCancel = [&](double fraction) {
        if (cancel_.exchange(false) || (s.progress && !s.progress(fraction, "render"))) throw Cancelled();
    };
    checkCancel(0.0);
    const auto start = Clock::now();
    const std::clock_t cpuStart = std::clock();  // includes llvmpipe's threads (same process)
    Camera camera = cameraIn;
    const int lod = interacting_ ? lodFactor_ : 1;
    applyLevelOfDetail(camera, s, lod);
    GpuScene& scene = impl_->scene;
    uploadSeconds_ = scene.upload(fields, t, s);  // only what changed
    checkCancel(0.1);
    scene.setView(fields, t, camera, s, hwTrilinear_.value_or(filtersInFullPrecision(impl_->glRenderer)));
    checkCancel(0.2);

    // Draw and read back floats.
    const auto t1 = Clock::now();
    impl_->window->SetSize(camera.width, camera.height);
    const size_t messagesBefore = vtkMessagesSize();
    impl_->window->Render();
    drawSeconds_ = secondsSince(t1);
    if (impl_->glRenderer.empty()) {
        impl_->window->MakeCurrent();
        if (const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER))) impl_->glRenderer = r;
    }
    RenderResult out = scene.result(t, messagesBefore);
    checkCancel(0.9);
    const bool chroma = t.chroma, isMax = t.kind == OperatorKind::Max;
    const int Wi = camera.width, Hi = camera.height;
    if (lod > 1) {
        out.luminance = upsample(out.luminance, cameraIn.width, cameraIn.height, lod);
        if (chroma) {
            out.a_star = upsample(out.a_star, cameraIn.width, cameraIn.height, lod);
            out.b_star = upsample(out.b_star, cameraIn.width, cameraIn.height, lod);
        }
        if (isMax) {
            out.projected = upsample(out.projected, cameraIn.width, cameraIn.height, lod);
            std::vector<std::uint8_t> hit(size_t(cameraIn.width) * cameraIn.height);
            for (int y = 0; y < cameraIn.height; ++y)
                for (int x = 0; x < cameraIn.width; ++x)
                    hit[size_t(y) * cameraIn.width + x] =
                        out.hit[size_t(std::min(y / lod, Hi - 1)) * Wi + std::min(x / lod, Wi - 1)];
            out.hit = std::move(hit);
        }
    }
    out.seconds = secondsSince(start);
    out.cpu_seconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    if (s.progress && !s.progress(1.0, "render")) throw Cancelled();
    if (callback_) callback_(out);
    return out;
}

std::unique_ptr<VolumeRenderer> makeVtkRenderer() { return std::make_unique<VtkGpuRenderer>(); }

void provideVtkRenderers(RendererRegistry& registry) { registry.provide(kVtkGpuName, makeVtkRenderer); }

}  // namespace hdrvr
