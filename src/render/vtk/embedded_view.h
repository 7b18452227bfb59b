#pragma once
// The VTK GPU path drawn interactively in a host's OpenGL context (the viewer's
// QOpenGLWidget; no Qt here, src/app/viewer/vtk_gl_view.h is the Qt side).
//
// A vtkGenericOpenGLRenderWindow that owns no context (toolchain.md §5): VTK asks the host to make
// its context current, asks whether it is, and asks for a repaint through the three hooks of Host.
// paint() renders the scene of VtkGpuRenderer (gpu_scene.h: the same pipeline, shader and float
// read-back, so the luminance is the GPU path's RenderResult exactly), turns the luminance into the
// display-referred image with the host's DisplayMap (the viewer's previewImage: exposure in f-stops,
// log-linear tone map or JND-range mapping, a*/b* hue), and draws that image with a textured quad
// (vtkOpenGLQuadHelper, nearest-texel sampling) into the host's framebuffer object, alpha 1. The
// tone mapping is the viewer's own code on the float luminance, never an 8-bit VTK colour TF.
//
// Camera: render/camera.h (orbit about the volume centre, zoom, reset; the orbit/zoom steps of the
// viewer's mouse conventions, camera.h orbitByDrag/zoomByDrag/zoomByWheel); pan moves the drawn
// image by whole pixels (as RenderView does). Level of detail: while interacting, images are
// rendered `factor`× smaller per axis with a `factor`× coarser step (applyLevelOfDetail) and drawn
// enlarged (each texel a factor × factor block).
//
// Not thread-safe: call everything from the host's GUI thread, with the host's context current in
// initialize(), paint() and finalize(). Needs an OpenGL 3.2 core context (Mesa llvmpipe under Xvfb
// works). No VTK header is included here (pimpl).
#include "render/camera.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"
#include "render/volume_renderer.h"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hdrvr {

class EmbeddedView {
public:
    struct Host {
        std::function<void()> makeCurrent;    // make the host's context current (a no-op when it is)
        std::function<bool()> isCurrent;      // whether the host's context is current on this thread
        std::function<void()> requestUpdate;  // schedule a repaint (VTK asks outside paint())
    };
    // The display-referred image of a result: width × height pixels of the result's luminance, rows
    // top-down, each 0xAARRGGBB (Qt's QRgb; the alpha is ignored).
    using DisplayMap = std::function<std::vector<std::uint32_t>(const RenderResult&)>;

    explicit EmbeddedView(Host host);
    ~EmbeddedView();
    EmbeddedView(const EmbeddedView&) = delete;
    EmbeddedView& operator=(const EmbeddedView&) = delete;

    // With the host's context current, once it exists (QOpenGLWidget::initializeGL). Throws Error when
    // the context is not OpenGL ≥ 3.2 (set a 3.2 core default surface format before the application).
    void initialize();
    // With the host's context current, before it goes away: releases VTK's OpenGL resources.
    void finalize();
    bool initialized() const;

    // What to render. Throws InputError for settings the GPU path does not take (checkRenderSettings:
    // step, early termination, shading limit). The tables must come from bind() on `fields`. The next
    // paint() renders again only when the volume texture (fields, tables) or the settings changed.
    void setScene(std::shared_ptr<const DerivedFields> fields, RenderTables tables, RenderSettings settings);
    void clearScene();
    bool hasScene() const;
    // The next paint() maps the last result again (no new render): for a new exposure or tone map.
    void setDisplayMap(DisplayMap map);

    // Camera; its width and height are set from paint()'s size.
    const Camera& camera() const { return camera_; }
    void setCamera(const Camera& camera);
    void orbit(double dxPixels, double dyPixels);  // render/camera.h orbitByDrag
    void zoomDrag(double dyPixels);                // camera.h zoomByDrag
    void zoomWheel(double notches);                // camera.h zoomByWheel (120 angle units a notch)
    void pan(double dxPixels, double dyPixels);    // moves the drawn image (view pixels, y down)
    void resetCamera();                            // camera.h resetView; pan (0, 0)
    std::array<double, 2> panOffset() const { return pan_; }

    // Level of detail while the user drags (factor ≥ 1, clamped to 16).
    void setInteracting(bool interacting, int factor = 4);
    bool interacting() const { return interacting_; }

    // Deferred full quality: paint() then ray casts only level-of-detail frames (tens of ms where a
    // full frame on a software rasteriser takes seconds on the host's GUI thread) and the host hands
    // over each full-quality frame rendered elsewhere (the viewer's render worker, the same GPU path)
    // through showResult().
    void setDeferFullQuality(bool on);
    bool defersFullQuality() const { return deferFull_; }
    // Shows `result`, rendered for `camera` with the current scene, as the full-quality frame; false
    // (and nothing changes) when the camera is not the view's current one (angles, zoom, size).
    bool showResult(RenderResult result, const Camera& camera);

    // Renders at width × height device pixels (÷ factor while interacting) and draws the display-
    // referred image into framebuffer object `fbo` (the host's default FBO) over a black background.
    // When nothing but the pan changed since the last frame it draws the last image again.
    // Never throws: a failure clears the frame to black and is kept in lastError().
    void paint(unsigned fbo, int width, int height);

    // The luminance etc. of the last painted frame (the GPU path's RenderResult, at the rendered size).
    const RenderResult& lastResult() const { return last_; }
    bool lastWasInteractive() const { return lastInteractive_; }
    // Seconds of the last paint: render, read-back, display map and draw.
    double lastFrameSeconds() const { return frameSeconds_; }
    int framesRendered() const { return rendered_; }  // paints that ray cast (not only redrew)
    // Seconds of the last paint that ray cast (render, read-back, display map, draw).
    double lastRenderSeconds() const { return renderSeconds_; }
    const std::string& lastError() const { return error_; }
    int framesPainted() const { return frames_; }
    std::string glRenderer() const { return glRenderer_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    Camera camera_;
    std::array<double, 2> pan_{0, 0};
    bool interacting_ = false, deferFull_ = false;
    int lodFactor_ = 4;
    RenderResult last_;
    bool lastInteractive_ = false;
    double frameSeconds_ = 0, renderSeconds_ = 0;
    std::string error_;
    int frames_ = 0, rendered_ = 0;
    bool viewDirty_ = true, sceneDirty_ = true, displayDirty_ = true;
    std::vector<std::uint32_t> image_;  // the display-referred image of last_
    std::string glRenderer_;
};

}  // namespace hdrvr
