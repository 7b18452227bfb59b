#pragma once
// The VTK GPU render path: the VolumeRenderer interface on vtkGPUVolumeRayCastMapper.
//
// VTK rasterises the volume's bounding box and launches one fragment per pixel; a shader replacement
// (exact_raycast_glsl.cpp) then integrates the ray as the CPU reference does (cpu/cpu_raycaster.h): the
// same camera rays through pixel centres, the same voxel box [−0.5, n − 0.5], steps of Δs mm cut at the
// planes through voxel centres (split_at_cells), midpoint or pre-integrated sampling, clamped
// trilinear interpolation, α = 1 − exp(−σ·Δs), sum, max with its kink samples, focus+context,
// padding, macro-cell skipping and early termination, reading the bound tables (RenderTables) at the
// same nodes. The shader is specialised per operator (preprocessor defines). The result leaves the GPU
// through a render pass into an RGBA32F target read back as floats (never an 8-bit framebuffer) and is
// mapped to cd/m² with the tables' black and peak on the CPU, as CpuRaycaster does.
//
// Phong shading limited to N JND (RenderSettings::shading) as CpuRaycaster: value-field normals by
// central differences at ±1 voxel, headlight, two-sided, the same ShadeTable (render/shade_table.h).
// RenderResult::samples / skipped_samples are counted per ray in the shader, as the CPU counts them,
// and read back from a second float target.
// Measured against the CPU at 512² (tests/render/vtk, llvmpipe): p99 ≤ 0.002 JND and max ≤ 0.23 JND for
// every operator, shading included, on the synthetic and the Stanford CT head; the test asserts p99 ≤ 1
// and max ≤ 3 JND with no pixel exempt. Without skipping, sample counts agree with the CPU's to 1e-5
// (its skipping differs: distance-field jumps, max guesses).
//
// Needs an X server (Xvfb works: Mesa llvmpipe) — toolchain.md §2. Not thread-safe: one renderer
// owns one OpenGL context; call it from one thread. No VTK header is included here (pimpl).
#include "render/renderer_registry.h"
#include "render/volume_renderer.h"

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

namespace hdrvr {

class VtkGpuRenderer final : public VolumeRenderer {
public:
    // Throws Error when there is no X display (DISPLAY unset), where VTK would abort the process.
    VtkGpuRenderer();
    ~VtkGpuRenderer() override;
    VtkGpuRenderer(const VtkGpuRenderer&) = delete;
    VtkGpuRenderer& operator=(const VtkGpuRenderer&) = delete;

    std::string name() const override { return kVtkGpuName; }
    // Throws InputError for bad settings (as the CPU renderer) or shading, Cancelled when progress
    // returns false or cancel() was called, Error when OpenGL cannot render (no X server, shader
    // compile failure).
    RenderResult render(const DerivedFields& fields, const RenderTables& tables, const Camera& camera,
                        const RenderSettings& settings) override;

    // Interactive use (the Qt viewer).
    // Level of detail: while `interacting` is set, images are rendered `factor`× smaller per axis
    // (and the step `factor`× coarser, at most 4 voxels) and enlarged by pixel replication to the
    // camera's size; set it back to false for the full-quality image when the camera stops.
    void setInteracting(bool interacting, int factor = 4);
    bool interacting() const { return interacting_; }
    // Called after every successful render with the result (on the rendering thread).
    void setRenderCallback(std::function<void(const RenderResult&)> callback) { callback_ = std::move(callback); }
    // Requests cancellation of the current/next render from any thread: render() throws Cancelled
    // at its next check (before upload, before drawing, after read-back). Cleared when it throws.
    void cancel() { cancel_ = true; }

    // Trilinear interpolation by the texture unit (one filtered fetch, fast) or by eight exact
    // texel fetches in the CPU's arithmetic (slow, bit-faithful). Default: the texture unit where it
    // filters in full precision (filtersInFullPrecision: llvmpipe), else the exact fetches; the
    // first render, before the GL renderer is known, uses the exact fetches.
    void setHardwareTrilinear(bool on) { hwTrilinear_ = on; }

    // Seconds of the last render spent on upload, GPU draw + read-back.
    double lastUploadSeconds() const { return uploadSeconds_; }
    double lastDrawSeconds() const { return drawSeconds_; }
    // OpenGL renderer string of the context (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"); empty before
    // the first render.
    std::string glRenderer() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    bool interacting_ = false;
    int lodFactor_ = 4;
    std::function<void(const RenderResult&)> callback_;
    std::atomic<bool> cancel_{false};
    double uploadSeconds_ = 0, drawSeconds_ = 0;
    std::optional<bool> hwTrilinear_;
};

// Factory for the renderer registry; throws as the constructor.
std::unique_ptr<VolumeRenderer> makeVtkRenderer();
// Gives `registry` the VTK GPU path's factory (kVtkGpuName).
void provideVtkRenderers(RendererRegistry& registry);

}  // namespace hdrvr
