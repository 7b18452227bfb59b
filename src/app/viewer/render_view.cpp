#include "app/viewer/render_view.h"

#include "app/viewer/crop_box_handles.h"
#include "app/viewer/orientation_marker.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

ViewDrag viewDragFor(const QMouseEvent& e) {
    if (e.button() == Qt::LeftButton && (e.modifiers() & Qt::ShiftModifier)) return ViewDrag::Pan;
    if (e.button() == Qt::LeftButton) return ViewDrag::Rotate;
    if (e.button() == Qt::MiddleButton) return ViewDrag::Pan;
    if (e.button() == Qt::RightButton) return ViewDrag::Zoom;
    return ViewDrag::None;
}

QString viewMouseHelp() {
    return QObject::tr("Left drag: rotate · Middle or Shift+left drag: pan · Right drag or wheel: zoom · "
                       "Double-click or R: reset");
}

RenderView::RenderView(QWidget* parent) : QWidget(parent) {
    setMinimumSize(256, 256);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(false);
    setAttribute(Qt::WA_OpaquePaintEvent);
    settle_.setSingleShot(true);
    settle_.setInterval(settleMs);
    connect(&settle_, &QTimer::timeout, this, [this] { emit cameraChanged(false); });
    setToolTip(viewMouseHelp());
    marker_ = new OrientationMarkerOverlay(this, [this] { return camera_; });
    connect(this, &RenderView::cameraChanged, marker_, [this] { marker_->update(); });
}

void RenderView::setImage(const QImage& image, const QString& caption) {
    image_ = image;
    caption_ = caption;
    update();
}

void RenderView::setCamera(const Camera& c) {
    camera_ = c;
    emit cameraChanged(false);
}

void RenderView::resetCamera() {
    resetView(camera_);
    pan_ = {0, 0};
    emit cameraChanged(false);
}

void RenderView::setCropHandles(CropBoxHandles* handles) {
    handles_ = handles;
    setMouseTracking(true);  // the handles' hover
    auto* overlay = new CropBoxOverlay(this, handles, [this] { return viewFrame(); });
    overlay->stackUnder(marker_);
    connect(this, &RenderView::cameraChanged, overlay, qOverload<>(&QWidget::update));
}

ViewFrame RenderView::viewFrame() const {
    ViewFrame f{camera_, imageRect()};
    f.camera.width = std::max(1, image_.width());
    f.camera.height = std::max(1, image_.height());
    return f;
}

void RenderView::setProgress(double f) {
    progress_ = f;
    update();
}

QRectF RenderView::imageRect() const {
    if (image_.isNull()) return {};
    const double s = std::min(width() / double(image_.width()), height() / double(image_.height()));
    const double w = image_.width() * s, h = image_.height() * s;
    return {(width() - w) / 2 + pan_.x(), (height() - h) / 2 + pan_.y(), w, h};
}

void RenderView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    if (!image_.isNull()) {
        p.setRenderHint(QPainter::SmoothPixmapTransform, true);
        p.drawImage(imageRect(), image_);
    }
    p.setPen(QColor(200, 200, 200));
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.9);
    p.setFont(f);
    // A translucent black box behind the caption keeps it readable on any image (grey text on a
    // bright sum or a white bone surface was lost).
    const QRect text = rect().adjusted(8, 6, -8, -6);
    if (!caption_.isEmpty())
        p.fillRect(p.boundingRect(text, Qt::AlignLeft | Qt::AlignTop, caption_).adjusted(-4, -3, 4, 3), QColor(0, 0, 0, 170));
    p.drawText(text, Qt::AlignLeft | Qt::AlignTop, caption_);
    if (progress_ >= 0) {
        const QRect bar(8, height() - 14, width() - 16, 6);
        p.fillRect(bar, QColor(60, 60, 60));
        p.fillRect(QRect(bar.x(), bar.y(), int(bar.width() * std::clamp(progress_, 0.0, 1.0)), bar.height()),
                   QColor(90, 160, 230));
    }
}

void RenderView::mousePressEvent(QMouseEvent* e) {
    last_ = e->position();
    if (handles_ && e->button() == Qt::LeftButton && !(e->modifiers() & Qt::ShiftModifier) &&
        handles_->press(e->position(), viewFrame())) {
        drag_ = Drag::None;
        return;
    }
    drag_ = viewDragFor(*e);
    dragging_ = drag_ != Drag::None;
}

void RenderView::mouseMoveEvent(QMouseEvent* e) {
    if (handles_ && drag_ == Drag::None && handles_->move(e->position(), viewFrame(), this)) return;
    if (drag_ == Drag::None) return;
    const QPointF d = e->position() - last_;
    last_ = e->position();
    switch (drag_) {
    case Drag::Rotate:
        orbitByDrag(camera_, d.x(), d.y());
        break;
    case Drag::Pan:
        pan_ += d;
        update();
        return;  // no new render: panning moves the image
    case Drag::Zoom:
        zoomByDrag(camera_, d.y());
        break;
    case Drag::None:
        break;
    }
    emit cameraChanged(true);
    settle_.start();
}

void RenderView::mouseReleaseEvent(QMouseEvent*) {
    if (handles_ && handles_->release(this)) return;
    const bool was = drag_ != Drag::None && drag_ != Drag::Pan;
    drag_ = Drag::None;
    dragging_ = false;
    settle_.stop();
    if (was) emit cameraChanged(false);
}

void RenderView::mouseDoubleClickEvent(QMouseEvent*) { resetCamera(); }

void RenderView::wheelEvent(QWheelEvent* e) {
    zoomByWheel(camera_, e->angleDelta().y() / 120.0);
    emit cameraChanged(true);
    settle_.start();
}

void RenderView::leaveEvent(QEvent* e) {
    if (handles_) handles_->leave(this);
    QWidget::leaveEvent(e);
}

void RenderView::resizeEvent(QResizeEvent* e) {
    QWidget::resizeEvent(e);
    emit resized();
}

void RenderView::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_R) resetCamera();
    else QWidget::keyPressEvent(e);
}

}  // namespace hdrvr::viewer
