#include "app/viewer/slice_view.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

const char* toString(SliceAxis a) {
    switch (a) {
    case SliceAxis::Axial: return "axial";
    case SliceAxis::Coronal: return "coronal";
    case SliceAxis::Sagittal: return "sagittal";
    }
    return "?";
}

int sliceCount(const Volume& v, SliceAxis axis) {
    return axis == SliceAxis::Axial ? v.dims[2] : axis == SliceAxis::Coronal ? v.dims[1] : v.dims[0];
}

std::pair<double, double> slicePixelMm(const Volume& v, SliceAxis axis) {
    switch (axis) {
    case SliceAxis::Axial: return {v.spacing_mm[0], v.spacing_mm[1]};
    case SliceAxis::Coronal: return {v.spacing_mm[0], v.spacing_mm[2]};
    case SliceAxis::Sagittal: return {v.spacing_mm[1], v.spacing_mm[2]};
    }
    return {1, 1};
}

QImage sliceImage(const Volume& v, SliceAxis axis, int index, WindowLevel wl) {
    if (v.voxelCount() == 0) return {};
    index = std::clamp(index, 0, sliceCount(v, axis) - 1);
    const int w = axis == SliceAxis::Sagittal ? v.dims[1] : v.dims[0];
    const int h = axis == SliceAxis::Axial ? v.dims[1] : v.dims[2];
    QImage img(w, h, QImage::Format_Grayscale8);
    const double lo = wl.level - wl.window / 2, scale = 255.0 / std::max(wl.window, 1e-6);
    // Slices are stacked along k; in the coronal and sagittal views the last slice is drawn at the top
    // (superior up for an axial series stacked from inferior to superior).
    for (int y = 0; y < h; ++y) {
        uchar* line = img.scanLine(y);
        for (int x = 0; x < w; ++x) {
            float hu;
            if (axis == SliceAxis::Axial) hu = v.at(x, y, index);
            else if (axis == SliceAxis::Coronal) hu = v.at(x, index, h - 1 - y);
            else hu = v.at(index, x, h - 1 - y);
            line[x] = static_cast<uchar>(std::clamp((double(hu) - lo) * scale, 0.0, 255.0));
        }
    }
    return img;
}

SliceView::SliceView(SliceAxis axis, QWidget* parent) : QWidget(parent), axis_(axis) {
    setMinimumSize(160, 160);
    setFocusPolicy(Qt::WheelFocus);
    setToolTip(tr("Wheel or Page Up/Down: slice · right drag: window (horizontal) / level (vertical)"));
}

void SliceView::setVolume(std::shared_ptr<const Volume> v) {
    volume_ = std::move(v);
    index_ = volume_ ? sliceCount(*volume_, axis_) / 2 : 0;
    refresh();
}

void SliceView::setWindowLevel(WindowLevel wl) {
    wl_ = wl;
    refresh();
}

void SliceView::setSlice(int index) {
    if (!volume_) return;
    const int i = std::clamp(index, 0, sliceCount(*volume_, axis_) - 1);
    if (i == index_ && !image_.isNull()) return;
    index_ = i;
    refresh();
    emit sliceChanged(index_);
}

void SliceView::refresh() {
    image_ = volume_ ? sliceImage(*volume_, axis_, index_, wl_) : QImage();
    update();
}

void SliceView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    if (!image_.isNull() && volume_) {
        const auto [sx, sy] = slicePixelMm(*volume_, axis_);
        const double wmm = image_.width() * sx, hmm = image_.height() * sy;
        const double s = std::min(width() / wmm, height() / hmm);
        const QRectF target((width() - wmm * s) / 2, (height() - hmm * s) / 2, wmm * s, hmm * s);
        p.setRenderHint(QPainter::SmoothPixmapTransform, true);
        p.drawImage(target, image_);
    }
    p.setPen(QColor(230, 200, 80));
    const int n = volume_ ? sliceCount(*volume_, axis_) : 0;
    p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignTop,
               QString("%1  %2/%3").arg(QString(toString(axis_)).toUpper()).arg(index_ + 1).arg(n));
    p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignBottom,
               QString("W %1  L %2 HU").arg(wl_.window, 0, 'f', 0).arg(wl_.level, 0, 'f', 0));
}

void SliceView::wheelEvent(QWheelEvent* e) { setSlice(index_ + (e->angleDelta().y() > 0 ? 1 : -1)); }

void SliceView::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_PageUp || e->key() == Qt::Key_Up) setSlice(index_ + 1);
    else if (e->key() == Qt::Key_PageDown || e->key() == Qt::Key_Down) setSlice(index_ - 1);
    else QWidget::keyPressEvent(e);
}

void SliceView::mousePressEvent(QMouseEvent* e) { last_ = e->position(); }

void SliceView::mouseMoveEvent(QMouseEvent* e) {
    if (!(e->buttons() & Qt::RightButton)) return;
    const QPointF d = e->position() - last_;
    last_ = e->position();
    WindowLevel wl = wl_;
    wl.window = std::max(1.0, wl.window * std::exp(0.01 * d.x()));
    wl.level += d.y() * std::max(1.0, wl.window / 200.0);
    setWindowLevel(wl);
    emit windowLevelDragged(wl);
}

}  // namespace hdrvr::viewer
