#include "app/viewer/render_view.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

RenderView::RenderView(QWidget* parent) : QWidget(parent) {
    setMinimumSize(256, 256);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(false);
    setAttribute(Qt::WA_OpaquePaintEvent);
    settle_.setSingleShot(true);
    settle_.setInterval(settleMs);
    connect(&settle_, &QTimer::timeout, this, [this] { emit cameraChanged(false); });
    setToolTip(tr("Left drag: rotate · Middle or Shift+left drag: pan · Right drag or wheel: zoom · "
                  "Double-click or R: reset"));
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
    const int w = camera_.width, h = camera_.height;
    camera_ = Camera{};
    camera_.width = w;
    camera_.height = h;
    pan_ = {0, 0};
    emit cameraChanged(false);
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
    p.drawText(rect().adjusted(8, 6, -8, -6), Qt::AlignLeft | Qt::AlignTop, caption_);
    if (progress_ >= 0) {
        const QRect bar(8, height() - 14, width() - 16, 6);
        p.fillRect(bar, QColor(60, 60, 60));
        p.fillRect(QRect(bar.x(), bar.y(), int(bar.width() * std::clamp(progress_, 0.0, 1.0)), bar.height()),
                   QColor(90, 160, 230));
    }
}

void RenderView::mousePressEvent(QMouseEvent* e) {
    last_ = e->position();
    if (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier)) drag_ = Drag::Pan;
    else if (e->button() == Qt::LeftButton) drag_ = Drag::Rotate;
    else if (e->button() == Qt::MiddleButton) drag_ = Drag::Pan;
    else if (e->button() == Qt::RightButton) drag_ = Drag::Zoom;
    else drag_ = Drag::None;
    dragging_ = drag_ != Drag::None;
}

void RenderView::mouseMoveEvent(QMouseEvent* e) {
    if (drag_ == Drag::None) return;
    const QPointF d = e->position() - last_;
    last_ = e->position();
    switch (drag_) {
    case Drag::Rotate:
        // Half a degree per pixel; dragging right turns the volume right (the viewer moves left).
        camera_.azimuth_deg = std::remainder(camera_.azimuth_deg - 0.5 * d.x(), 360.0);
        camera_.elevation_deg = std::clamp(camera_.elevation_deg + 0.5 * d.y(), -89.0, 89.0);
        break;
    case Drag::Pan:
        pan_ += d;
        update();
        return;  // no new render: panning moves the image
    case Drag::Zoom:
        camera_.zoom = std::clamp(camera_.zoom * std::exp(-0.01 * d.y()), 0.1, 20.0);
        break;
    case Drag::None:
        break;
    }
    emit cameraChanged(true);
    settle_.start();
}

void RenderView::mouseReleaseEvent(QMouseEvent*) {
    const bool was = drag_ != Drag::None && drag_ != Drag::Pan;
    drag_ = Drag::None;
    dragging_ = false;
    settle_.stop();
    if (was) emit cameraChanged(false);
}

void RenderView::mouseDoubleClickEvent(QMouseEvent*) { resetCamera(); }

void RenderView::wheelEvent(QWheelEvent* e) {
    const double notches = e->angleDelta().y() / 120.0;
    camera_.zoom = std::clamp(camera_.zoom * std::pow(1.1, notches), 0.1, 20.0);
    emit cameraChanged(true);
    settle_.start();
}

void RenderView::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_R) resetCamera();
    else QWidget::keyPressEvent(e);
}

}  // namespace hdrvr::viewer
