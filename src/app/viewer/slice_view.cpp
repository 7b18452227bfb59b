#include "app/viewer/slice_view.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

int sliceCount(const Volume& v, SliceAxis axis) { return v.voxelCount() ? sliceStack(v, axis).count : 0; }

namespace {

SliceImage resampled(const Volume& v, SliceAxis axis, int index, SliceConvention convention) {
    SliceOptions o;
    o.convention = convention;
    return resampleSlice(v, sliceGeometry(v, axis, slicePoint(v, axis, index, volumeCentre(v)), o));
}

QImage windowed(const SliceImage& s, WindowLevel wl) {
    const std::vector<std::uint8_t> grey = windowSlice(s, wl);
    const SliceGeometry& g = s.geometry;
    QImage img(g.width, g.height, QImage::Format_Grayscale8);
    for (int y = 0; y < g.height; ++y) std::copy_n(&grey[size_t(y) * g.width], g.width, img.scanLine(y));
    return img;
}

}  // namespace

QImage sliceImage(const Volume& v, SliceAxis axis, int index, WindowLevel wl, SliceConvention convention,
                  SliceGeometry* geometry) {
    if (v.voxelCount() == 0) return {};
    const SliceImage s = resampled(v, axis, index, convention);
    if (geometry) *geometry = s.geometry;
    return windowed(s, wl);
}

SliceView::SliceView(SliceAxis axis, QWidget* parent) : QWidget(parent), axis_(axis) {
    setMinimumSize(160, 160);
    setFocusPolicy(Qt::WheelFocus);
    setToolTip(tr("Wheel or Page Up/Down: slice · right drag: window (horizontal) / level (vertical)"));
}

void SliceView::setVolume(std::shared_ptr<const Volume> v) {
    volume_ = std::move(v);
    stale_ = false;
    staleNote_.clear();
    index_ = volume_ ? sliceCount(*volume_, axis_) / 2 : 0;
    refresh();
}

void SliceView::setStale(const QString& note) {
    stale_ = true;
    staleNote_ = note;
    volume_.reset();
    image_ = QImage();
    slice_ = {};
    update();
}

void SliceView::setWindowLevel(WindowLevel wl) {
    wl_ = wl;
    refresh(false);
}

void SliceView::setConvention(SliceConvention c) {
    convention_ = c;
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

QString SliceView::valueUnit() const { return volume_ ? QString(sliceValueUnit(*volume_)) : QString(); }

void SliceView::refresh(bool resample) {
    // A window/level change re-windows the resampled plane; only a new plane resamples.
    if (!volume_ || volume_->voxelCount() == 0) {
        image_ = QImage();
        slice_ = {};
    } else {
        if (resample || slice_.values.empty()) slice_ = resampled(*volume_, axis_, index_, convention_);
        geometry_ = slice_.geometry;
        image_ = windowed(slice_, wl_);
    }
    update();
}

QRectF SliceView::imageRect() const {
    if (image_.isNull()) return {};
    // Margins for the edge letters, so they never cover the image: above and below, a line for the
    // letter and one for the title or the window/level text beside it.
    const double fh = fontMetrics().height();
    const double mx = fontMetrics().horizontalAdvance("MMM") + 8, my = 2 * fh + 8;
    const double w = std::max(1.0, width() - 2 * mx), h = std::max(1.0, height() - 2 * my);
    const double s = std::min(w / image_.width(), h / image_.height());
    return {(width() - image_.width() * s) / 2, (height() - image_.height() * s) / 2, image_.width() * s,
            image_.height() * s};
}

void SliceView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    const QRectF target = imageRect();
    if (!image_.isNull()) {
        p.setRenderHint(QPainter::SmoothPixmapTransform, true);
        p.drawImage(target, image_);
        // The orientation letters, centred on each edge of the image.
        p.setPen(QColor(255, 220, 64));
        QFont f = p.font();
        f.setBold(true);
        p.setFont(f);
        const QFontMetrics fm(f);
        const EdgeLabels& l = geometry_.labels;
        const double gap = 3;
        p.drawText(QRectF(target.left(), target.top() - fm.height() - gap, target.width(), fm.height()), Qt::AlignCenter,
                   QString::fromStdString(l.top));
        p.drawText(QRectF(target.left(), target.bottom() + gap, target.width(), fm.height()), Qt::AlignCenter,
                   QString::fromStdString(l.bottom));
        const double lw = fm.horizontalAdvance("MMM");
        p.drawText(QRectF(target.left() - lw - gap, target.center().y() - fm.height() / 2.0, lw, fm.height()),
                   Qt::AlignRight | Qt::AlignVCenter, QString::fromStdString(l.left));
        p.drawText(QRectF(target.right() + gap, target.center().y() - fm.height() / 2.0, lw, fm.height()),
                   Qt::AlignLeft | Qt::AlignVCenter, QString::fromStdString(l.right));
    }
    p.setPen(QColor(230, 200, 80));
    p.setFont(font());
    if (stale_) {
        p.drawText(rect(), Qt::AlignCenter, staleNote_);
        return;
    }
    const int n = volume_ ? sliceCount(*volume_, axis_) : 0;
    p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignTop,
               QString("%1  %2/%3").arg(QString(toString(axis_)).toUpper()).arg(index_ + 1).arg(n));
    if (volume_)
        p.drawText(rect().adjusted(6, 4, -6, -4), Qt::AlignLeft | Qt::AlignBottom,
                   QString("W %1  L %2 %3").arg(wl_.window, 0, 'f', 0).arg(wl_.level, 0, 'f', 0).arg(valueUnit()));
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
