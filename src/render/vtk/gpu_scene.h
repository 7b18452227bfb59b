#pragma once
// The scene of the VTK GPU path (vtk_renderer.h), shared by its two hosts: VtkGpuRenderer (an
// offscreen vtkRenderWindow of its own) and EmbeddedView (a vtkGenericOpenGLRenderWindow drawing in
// a host's OpenGL context). One pipeline: vtkGPUVolumeRayCastMapper with the CPU reference's integral
// in a shader replacement (exact_raycast_glsl.cpp), rendered by FloatReadbackPass into an RGBA32F
// target and read back as floats, then mapped to cd/m² as CpuRaycaster does.
// Internal to src/render/vtk (includes VTK headers through its users only; pimpl).
#include "render/volume_renderer.h"

#include <memory>
#include <string>

class vtkRenderWindow;
class vtkWindow;

namespace hdrvr {

// Whether the texture unit of this OpenGL renderer (GL_RENDERER string) filters trilinearly in full
// float precision, so that one filtered fetch equals the CPU's interpolation: Mesa's software
// rasterisers (llvmpipe, softpipe) do. GPU texture units typically use fixed-point fractional weights
// (about 8 bits), which can break the GPU path's 3 JND bound at sharp edges — not measured here (no
// GPU): unknown renderers get the eight exact fetches.
bool filtersInFullPrecision(const std::string& glRenderer);
// Level of detail: the image `factor`× smaller per axis and the step `factor`× coarser (at most 4
// voxels). factor 1 leaves both as they are.
void applyLevelOfDetail(Camera& camera, RenderSettings& s, int factor);
// VTK's messages since the start of the process (library code never prints: VTK writes to a string).
std::string vtkMessagesSince(size_t offset);
size_t vtkMessagesSize();

class GpuScene {
public:
    // Adds the scene's renderer (with the float read-back pass) to `window`, which must outlive it.
    explicit GpuScene(vtkRenderWindow* window);
    ~GpuScene();
    GpuScene(const GpuScene&) = delete;
    GpuScene& operator=(const GpuScene&) = delete;

    // Uploads the volume texture (operand, gradient for context, padding mask, tables, macro cells)
    // when it differs from the one on the GPU. Returns seconds spent; `changed` (if given) says
    // whether the texture changed.
    double upload(const DerivedFields& fields, const RenderTables& tables, const RenderSettings& s,
                  bool* changed = nullptr);
    // Camera and shader uniforms for the next window->Render(); `camera` has the image size rendered.
    // Throws InputError for a bad camera.
    void setView(const DerivedFields& fields, const RenderTables& tables, const Camera& camera,
                 const RenderSettings& s, bool hardwareTrilinear);
    // After window->Render(): the floats read back, assembled as CpuRaycaster does after its loop.
    // Throws Error when the read-back has the wrong size or no fragment ran the shader, quoting VTK's
    // messages from `messagesFrom` (vtkMessagesSize() before rendering).
    RenderResult result(const RenderTables& tables, size_t messagesFrom) const;
    // The read-back size of the last render (pixels).
    int width() const;
    int height() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace hdrvr
