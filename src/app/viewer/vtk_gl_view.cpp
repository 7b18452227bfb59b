#include "app/viewer/vtk_gl_view.h"

#include "app/viewer/orientation_marker.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QLabel>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hdrvr::viewer {

void setHostedViewSurfaceFormat() {
    QSurfaceFormat f;
    f.setRenderableType(QSurfaceFormat::OpenGL);
    f.setVersion(3, 2);
    f.setProfile(QSurfaceFormat::CoreProfile);
    f.setRedBufferSize(8);
    f.setGreenBufferSize(8);
    f.setBlueBufferSize(8);
    f.setAlphaBufferSize(8);
    f.setDepthBufferSize(24);
    f.setStencilBufferSize(0);
    f.setSamples(0);
    QSurfaceFormat::setDefaultFormat(f);
}

VtkGlView::VtkGlView(QWidget* parent) : QOpenGLWidget(parent) {
    setMinimumSize(256, 256);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(false);
    EmbeddedView::Host host;
    // Never QOpenGLWidget::makeCurrent here: it re-binds Qt's FBO behind VTK's state cache
    // (toolchain.md §5); making the context current on its surface is enough.
    host.makeCurrent = [this] {
        if (context() && QOpenGLContext::currentContext() != context()) context()->makeCurrent(context()->surface());
    };
    host.isCurrent = [this] { return context() && QOpenGLContext::currentContext() == context(); };
    host.requestUpdate = [this] { update(); };
    view_ = std::make_unique<EmbeddedView>(std::move(host));
    // The caption as RenderView draws it, in a child label over the GL image (Qt composites it).
    caption_ = new QLabel(this);
    caption_->setAttribute(Qt::WA_TransparentForMouseEvents);
    caption_->setStyleSheet("QLabel { color: rgb(200, 200, 200); background: transparent; }");
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.9);
    caption_->setFont(f);
    caption_->move(8, 6);
    // The orientation marker over the GL image, as RenderView has it; it follows every painted frame.
    marker_ = new OrientationMarkerOverlay(this, [this] { return view_->camera(); });
    connect(this, &VtkGlView::framePainted, marker_, [this] { marker_->update(); });
    settle_.setSingleShot(true);
    settle_.setInterval(settleMs);
    connect(&settle_, &QTimer::timeout, this, [this] {
        if (drag_ == Drag::None || drag_ == Drag::Rotate || drag_ == Drag::Zoom) settle();
    });
    setToolTip(viewMouseHelp());
}

VtkGlView::~VtkGlView() {
    disconnect(contextGone_);  // the context outlives this body (QOpenGLWidget's destructor ends it)
    if (view_->initialized()) {
        makeCurrent();
        view_->finalize();
        doneCurrent();
    }
}

void VtkGlView::setScene(std::shared_ptr<const DerivedFields> fields, const RenderTables& tables, const RenderSettings& s,
                         bool preview) {
    view_->setScene(std::move(fields), tables, s);
    view_->setInteracting(preview || drag_ != Drag::None || settle_.isActive(), lodFactor);
    update();
}

void VtkGlView::setDisplay(std::shared_ptr<const DisplayProfile> screen, ToneMap toneMap, double exposureStops) {
    screen_ = std::move(screen);
    toneMap_ = toneMap;
    exposure_ = exposureStops;
    view_->setDisplayMap([screen = screen_, toneMap, exposureStops](const RenderResult& r) {
        std::vector<std::uint32_t> out;
        if (!screen) return out;
        const QImage img = previewImage(r.luminance, r.a_star, r.b_star, *screen, toneMap, exposureStops)
                               .convertToFormat(QImage::Format_RGB32);
        out.resize(size_t(img.width()) * size_t(img.height()));
        for (int y = 0; y < img.height(); ++y)
            std::memcpy(out.data() + size_t(y) * img.width(), img.constScanLine(y), sizeof(QRgb) * size_t(img.width()));
        return out;
    });
    update();
}

void VtkGlView::setCaption(const QString& caption) {
    caption_->setText(caption);
    caption_->adjustSize();
}

bool VtkGlView::showResult(const RenderResult& r, const Camera& camera) {
    const bool taken = view_->showResult(r, camera);
    if (taken) update();
    return taken;
}

void VtkGlView::setCamera(const Camera& c) {
    view_->setCamera(c);
    update();
}

void VtkGlView::resetCamera() {
    view_->resetCamera();
    view_->setInteracting(false, lodFactor);
    settledPending_ = true;
    update();
}

void VtkGlView::setCropHandles(CropBoxHandles* handles) {
    handles_ = handles;
    setMouseTracking(true);  // the handles' hover
    auto* overlay = new CropBoxOverlay(this, handles, [this] { return viewFrame(); });
    overlay->stackUnder(marker_);
    connect(this, &VtkGlView::framePainted, overlay, qOverload<>(&QWidget::update));
}

ViewFrame VtkGlView::viewFrame() const {
    // EmbeddedView::paint draws the image over the whole framebuffer, moved by the pan in whole pixels.
    const qreal dpr = devicePixelRatioF();
    ViewFrame f{view_->camera(), {}};
    f.camera.width = std::max(1, int(width() * dpr + 0.5));
    f.camera.height = std::max(1, int(height() * dpr + 0.5));
    const auto pan = view_->panOffset();
    f.imageRect = QRectF(std::lround(pan[0]) / dpr, std::lround(pan[1]) / dpr, width(), height());
    return f;
}

void VtkGlView::initializeGL() {
    try {
        view_->initialize();
    } catch (const std::exception& e) {
        initError_ = QString::fromStdString(e.what());  // paint() then draws nothing
        return;
    }
    contextGone_ = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        makeCurrent();
        view_->finalize();
        doneCurrent();
    });
}

void VtkGlView::resizeGL(int, int) { update(); }

void VtkGlView::paintGL() {
    const qreal dpr = devicePixelRatioF();
    const int w = int(width() * dpr + 0.5), h = int(height() * dpr + 0.5);
    view_->paint(defaultFramebufferObject(), w, h);
    emit framePainted(view_->lastWasInteractive());
    if (view_->defersFullQuality() && (w != paintedW_ || h != paintedH_)) {
        // A new size (the first paint, a resize): the full-quality frame the host renders elsewhere
        // must be rendered again at it.
        paintedW_ = w;
        paintedH_ = h;
        settledPending_ = true;
    }
    if (settledPending_ && !view_->interacting()) {
        // After the full-quality frame: the main window's float render then does not share the
        // (llvmpipe: CPU) cores with this frame.
        settledPending_ = false;
        QTimer::singleShot(0, this, [this] { emit cameraChanged(false); });
    }
}

void VtkGlView::interact() {
    view_->setInteracting(true, lodFactor);
    update();
    settle_.start();
    emit cameraChanged(true);
}

void VtkGlView::settle() {
    settle_.stop();
    view_->setInteracting(false, lodFactor);
    settledPending_ = true;
    update();
}

void VtkGlView::mousePressEvent(QMouseEvent* e) {
    last_ = e->position();
    if (handles_ && e->button() == Qt::LeftButton && !(e->modifiers() & Qt::ShiftModifier) &&
        handles_->press(e->position(), viewFrame())) {
        drag_ = Drag::None;
        return;
    }
    drag_ = viewDragFor(*e);
}

void VtkGlView::mouseMoveEvent(QMouseEvent* e) {
    if (handles_ && drag_ == Drag::None && handles_->move(e->position(), viewFrame(), this)) return;
    if (drag_ == Drag::None) return;
    const QPointF d = e->position() - last_;
    last_ = e->position();
    switch (drag_) {
    case Drag::Rotate:
        view_->orbit(d.x(), d.y());
        break;
    case Drag::Pan:
        view_->pan(d.x(), d.y());
        update();
        return;  // no new render: panning moves the image
    case Drag::Zoom:
        view_->zoomDrag(d.y());
        break;
    case Drag::None:
        break;
    }
    interact();
}

void VtkGlView::mouseReleaseEvent(QMouseEvent*) {
    if (handles_ && handles_->release(this)) return;
    const bool was = drag_ != Drag::None && drag_ != Drag::Pan;
    drag_ = Drag::None;
    if (was) settle();
}

void VtkGlView::mouseDoubleClickEvent(QMouseEvent*) { resetCamera(); }

void VtkGlView::wheelEvent(QWheelEvent* e) {
    view_->zoomWheel(e->angleDelta().y() / 120.0);
    interact();
}

void VtkGlView::leaveEvent(QEvent* e) {
    if (handles_) handles_->leave(this);
    QOpenGLWidget::leaveEvent(e);
}

void VtkGlView::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_R) resetCamera();
    else QOpenGLWidget::keyPressEvent(e);
}

}  // namespace hdrvr::viewer
