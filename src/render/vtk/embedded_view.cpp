#include "render/vtk/embedded_view.h"

#include "core/error.h"
#include "render/vtk/gpu_scene.h"

#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkOpenGLQuadHelper.h>
#include <vtkOpenGLShaderCache.h>
#include <vtkOpenGLState.h>
#include <vtkShaderProgram.h>
#include <vtkSmartPointer.h>
#include <vtkTextureObject.h>
#include <vtk_glew.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hdrvr {

namespace {
// The display-referred image (QRgb words, rows top-down, uploaded as RGBA bytes: B, G, R, A on a
// little-endian machine) drawn with nearest-texel sampling, so each 8-bit code reaches the host's
// RGBA8 framebuffer unchanged.
const char* const kImageFS = R"GLSL(//VTK::System::Dec
in vec2 texCoord;
uniform sampler2D hd_image;
//VTK::Output::Dec
void main() {
  vec4 c = texture(hd_image, vec2(texCoord.x, 1.0 - texCoord.y));
  gl_FragData[0] = vec4(c.b, c.g, c.r, 1.0);
}
)GLSL";
}  // namespace

struct EmbeddedView::Impl {
    Host host;
    vtkNew<vtkGenericOpenGLRenderWindow> window;
    GpuScene scene{window};
    std::unique_ptr<vtkOpenGLQuadHelper> quad;
    vtkSmartPointer<vtkTextureObject> texture;
    bool initialized = false, inPaint = false;
    std::shared_ptr<const DerivedFields> fields;
    RenderTables tables;
    RenderSettings settings;
    DisplayMap displayMap;

    explicit Impl(Host h) : host(std::move(h)) {
        window->SetReadyForRendering(false);  // until the host's context exists
        window->SetFrameBlitModeToNoBlit();   // paint() draws into the host's FBO itself
        window->SetMultiSamples(0);
        window->AddObserver(vtkCommand::WindowMakeCurrentEvent, this, &Impl::onMakeCurrent);
        window->AddObserver(vtkCommand::WindowIsCurrentEvent, this, &Impl::onIsCurrent);
        window->AddObserver(vtkCommand::WindowFrameEvent, this, &Impl::onFrame);
    }
    void onMakeCurrent(vtkObject*, unsigned long, void*) {
        if (host.makeCurrent) host.makeCurrent();
    }
    void onIsCurrent(vtkObject*, unsigned long, void* callData) {
        if (callData) *static_cast<bool*>(callData) = host.isCurrent ? host.isCurrent() : false;
    }
    void onFrame(vtkObject*, unsigned long, void*) {
        if (!inPaint && host.requestUpdate) host.requestUpdate();
    }

    void releaseDrawResources() {
        if (quad) quad->ReleaseGraphicsResources(window);
        quad.reset();
        if (texture) texture->ReleaseGraphicsResources(window);
        texture = nullptr;
    }

    // Uploads the display-referred image and draws it at viewport (x, y, w, h) of the bound FBO.
    void drawImage(const std::vector<std::uint32_t>& rgba, int iw, int ih, int x, int y, int w, int h) {
        vtkOpenGLState* state = window->GetState();
        if (!texture) {
            texture = vtkSmartPointer<vtkTextureObject>::New();
            texture->SetContext(window);
            texture->SetMinificationFilter(vtkTextureObject::Nearest);
            texture->SetMagnificationFilter(vtkTextureObject::Nearest);
            texture->SetWrapS(vtkTextureObject::ClampToEdge);
            texture->SetWrapT(vtkTextureObject::ClampToEdge);
        }
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        if (!texture->Create2DFromRaw(unsigned(iw), unsigned(ih), 4, VTK_UNSIGNED_CHAR,
                                      const_cast<std::uint32_t*>(rgba.data())))
            throw Error("embedded VTK view: cannot upload the " + std::to_string(iw) + "x" + std::to_string(ih) +
                        " display image as a texture");
        if (!quad) quad = std::make_unique<vtkOpenGLQuadHelper>(window, nullptr, kImageFS, "");
        if (!quad->Program)
            throw Error("embedded VTK view: the image shader did not compile; VTK said: " + vtkMessagesSince(0));
        window->GetShaderCache()->ReadyShaderProgram(quad->Program);
        state->vtkglViewport(x, y, w, h);
        texture->Activate();
        quad->Program->SetUniformi("hd_image", texture->GetTextureUnit());
        quad->Render();
        texture->Deactivate();
    }
};

EmbeddedView::EmbeddedView(Host host) : impl_(std::make_unique<Impl>(std::move(host))) {}

EmbeddedView::~EmbeddedView() {
    if (impl_->initialized) finalize();
}

void EmbeddedView::initialize() {
    if (impl_->initialized) return;
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major < 3 || (major == 3 && minor < 2))
        throw Error("embedded VTK view: the host's OpenGL context is " + std::to_string(major) + "." +
                    std::to_string(minor) + "; expected OpenGL 3.2 or later (a 3.2 core default surface format)");
    impl_->window->SetOwnContext(0);
    impl_->window->SetReadyForRendering(true);
    impl_->window->OpenGLInitContext();
    if (const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER))) glRenderer_ = r;
    impl_->initialized = true;
}

void EmbeddedView::finalize() {
    if (!impl_->initialized) return;
    impl_->releaseDrawResources();
    impl_->window->Finalize();  // releases the scene's textures and shaders (makes the host current)
    impl_->window->SetReadyForRendering(false);
    impl_->initialized = false;
}

bool EmbeddedView::initialized() const { return impl_->initialized; }

void EmbeddedView::setScene(std::shared_ptr<const DerivedFields> fields, RenderTables tables, RenderSettings settings) {
    checkRenderSettings(settings);
    if (!fields) throw InputError("embedded VTK view: no derived fields; expected the volume's fields");
    settings.progress = nullptr;  // paint() runs on the GUI thread: nothing to report or cancel
    impl_->fields = std::move(fields);
    impl_->tables = std::move(tables);
    impl_->settings = std::move(settings);
    sceneDirty_ = true;
    if (impl_->host.requestUpdate) impl_->host.requestUpdate();
}

void EmbeddedView::clearScene() {
    impl_->fields.reset();
    last_ = RenderResult{};
    image_.clear();
    if (impl_->host.requestUpdate) impl_->host.requestUpdate();
}

bool EmbeddedView::hasScene() const { return impl_->fields != nullptr; }
void EmbeddedView::setDisplayMap(DisplayMap map) {
    impl_->displayMap = std::move(map);
    displayDirty_ = true;
}

void EmbeddedView::setDeferFullQuality(bool on) {
    deferFull_ = on;
    if (impl_->host.requestUpdate) impl_->host.requestUpdate();
}

bool EmbeddedView::showResult(RenderResult result, const Camera& c) {
    const Camera& v = camera_;
    if (!impl_->fields || result.luminance.empty() || c.width != v.width || c.height != v.height ||
        c.projection != v.projection || c.azimuth_deg != v.azimuth_deg || c.elevation_deg != v.elevation_deg ||
        c.zoom != v.zoom || c.fov_deg != v.fov_deg || result.luminance.width != v.width || result.luminance.height != v.height)
        return false;
    last_ = std::move(result);
    lastInteractive_ = false;
    viewDirty_ = sceneDirty_ = false;
    displayDirty_ = true;
    if (impl_->host.requestUpdate) impl_->host.requestUpdate();
    return true;
}

void EmbeddedView::setCamera(const Camera& c) {
    camera_ = c;
    viewDirty_ = true;
}
void EmbeddedView::orbit(double dx, double dy) {
    orbitByDrag(camera_, dx, dy);
    viewDirty_ = true;
}
void EmbeddedView::zoomDrag(double dy) {
    zoomByDrag(camera_, dy);
    viewDirty_ = true;
}
void EmbeddedView::zoomWheel(double notches) {
    zoomByWheel(camera_, notches);
    viewDirty_ = true;
}
void EmbeddedView::pan(double dx, double dy) {
    pan_[0] += dx;
    pan_[1] += dy;
}
void EmbeddedView::resetCamera() {
    resetView(camera_);
    pan_ = {0, 0};
    viewDirty_ = true;
}

void EmbeddedView::setInteracting(bool interacting, int factor) {
    if (interacting != interacting_ || std::clamp(factor, 1, 16) != lodFactor_) viewDirty_ = true;
    interacting_ = interacting;
    lodFactor_ = std::clamp(factor, 1, 16);
}

void EmbeddedView::paint(unsigned fbo, int width, int height) {
    if (!impl_->initialized || width <= 0 || height <= 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    Impl& m = *impl_;
    m.inPaint = true;
    vtkOpenGLState* state = m.window->GetState();
    state->Reset();  // the host changed GL state behind VTK's cache since the last frame
    state->Push();
    if (camera_.width != width || camera_.height != height) viewDirty_ = true;
    camera_.width = width;
    camera_.height = height;
    bool didRender = false;
    try {
        if (!m.fields) {
            image_.clear();
        } else if (viewDirty_ || sceneDirty_ || last_.luminance.empty()) {
            Camera cam = camera_;
            RenderSettings s = m.settings;
            const int lod = interacting_ || deferFull_ ? lodFactor_ : 1;
            applyLevelOfDetail(cam, s, lod);
            image_.clear();
            const bool upload = sceneDirty_ || last_.luminance.empty();  // a new camera needs no new texture
            viewDirty_ = sceneDirty_ = false;
            displayDirty_ = true;
            if (!m.displayMap) throw Error("embedded VTK view: no display map; expected the host's tone map");
            if (upload) m.scene.upload(*m.fields, m.tables, s);
            m.scene.setView(*m.fields, m.tables, cam, s, filtersInFullPrecision(glRenderer_));
            m.window->SetSize(cam.width, cam.height);
            const size_t messages = vtkMessagesSize();
            m.window->Render();
            last_ = m.scene.result(m.tables, messages);
            lastInteractive_ = lod > 1;
            ++rendered_;
            didRender = true;
        }
        if (m.fields && displayDirty_ && !last_.luminance.empty()) {
            if (!m.displayMap) throw Error("embedded VTK view: no display map; expected the host's tone map");
            image_ = m.displayMap(last_);
            displayDirty_ = false;
            if (image_.size() != last_.luminance.pixels()) {
                const size_t n = image_.size();
                image_.clear();
                throw Error("embedded VTK view: the display map gave " + std::to_string(n) + " pixels; expected " +
                            std::to_string(last_.luminance.width) + "x" + std::to_string(last_.luminance.height));
            }
        }
        error_.clear();
    } catch (const std::exception& e) {
        error_ = e.what();
        image_.clear();
    }
    // Draw into the host's framebuffer: black, then the image (moved by the pan, y up in GL).
    state->PushFramebufferBindings();
    state->vtkglBindFramebuffer(GL_FRAMEBUFFER, fbo);
    const GLenum attachment = fbo == 0 ? GL_BACK : GL_COLOR_ATTACHMENT0;
    glDrawBuffers(1, &attachment);
    state->vtkglDisable(GL_SCISSOR_TEST);
    state->vtkglDisable(GL_DEPTH_TEST);
    state->vtkglDisable(GL_BLEND);
    state->vtkglViewport(0, 0, width, height);
    state->vtkglColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    state->vtkglClearColor(0, 0, 0, 1);
    state->vtkglClear(GL_COLOR_BUFFER_BIT);
    if (!image_.empty()) {
        try {
            m.drawImage(image_, last_.luminance.width, last_.luminance.height, int(std::lround(pan_[0])),
                        -int(std::lround(pan_[1])), width, height);
        } catch (const std::exception& e) {
            error_ = e.what();
        }
    }
    state->PopFramebufferBindings();
    state->Pop();
    m.inPaint = false;
    ++frames_;
    frameSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (didRender) renderSeconds_ = frameSeconds_;
}

}  // namespace hdrvr
