#include "app/viewer/slice_view.h"

#include "core/error.h"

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

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub3(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

QColor qcolour(Rgb8 c) { return QColor(c.r, c.g, c.b); }

// Measurement colours: clear of the reference lines' red, yellow and green.
const QColor kDistanceColour(255, 150, 40);
const QColor kRoiColour(40, 220, 255);

// Text with a dark outline, readable over any grey.
void outlinedText(QPainter& p, const QPointF& at, const QString& text, const QColor& colour) {
    p.setPen(QColor(0, 0, 0));
    for (const QPointF d : {QPointF(1, 1), QPointF(-1, -1), QPointF(1, -1), QPointF(-1, 1)}) p.drawText(at + d, text);
    p.setPen(colour);
    p.drawText(at, text);
}

constexpr int kFastStep = 10;  // slices per step with Shift

}  // namespace

QString SliceMeasurement::text(const QString& unit) const {
    const QString name = QString(toString(plane));
    if (kind == SliceTool::Distance) return QString("%1 · distance %2 mm").arg(name).arg(distance_mm, 0, 'f', 1);
    return QString("%1 · ROI mean %2 %3, SD %4, min %5, max %6, area %7 mm²")
        .arg(name)
        .arg(stats.mean, 0, 'f', 1)
        .arg(unit)
        .arg(stats.sd, 0, 'f', 1)
        .arg(stats.min, 0, 'f', 1)
        .arg(stats.max, 0, 'f', 1)
        .arg(stats.area_mm2, 0, 'f', 1);
}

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
    setMouseTracking(true);  // the cursor readout follows the mouse without a button held
    setToolTip(tr("Left click/drag: move the crosshair (or measure, with a measurement tool) · wheel or Page Up/Down: "
                  "slice, Shift: ×%1 · Ctrl+wheel: zoom · middle or Shift+left drag: pan · right drag: window "
                  "(horizontal) / level (vertical)")
                   .arg(kFastStep));
}

void SliceView::setVolume(std::shared_ptr<const Volume> v) {
    volume_ = std::move(v);
    stale_ = false;
    staleNote_.clear();
    index_ = volume_ ? sliceCount(*volume_, axis_) / 2 : 0;
    crosshair_ = volume_ && volume_->voxelCount() ? volumeCentre(*volume_) : Vec3{};
    zoom_ = 1;
    pan_ = {};
    readout_.clear();
    clearMeasurements();
    refresh();
}

void SliceView::setStale(const QString& note) {
    stale_ = true;
    staleNote_ = note;
    volume_.reset();
    image_ = QImage();
    slice_ = {};
    readout_.clear();
    clearMeasurements();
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

void SliceView::setCrosshair(const Vec3& p) {
    crosshair_ = p;
    update();
}

void SliceView::setCropBox(const std::optional<CropBox>& box) {
    cropBox_ = box;
    update();
}

void SliceView::setZoom(double zoom) {
    zoom_ = std::clamp(zoom, 0.25, 32.0);
    if (zoom_ == 1) pan_ = {};
    update();
}

void SliceView::clearMeasurements() {
    const bool had = !measurements_.empty() || pending_;
    measurements_.clear();
    pending_.reset();
    if (drag_ == Drag::Measure) drag_ = Drag::None;
    if (had) emit measurementsChanged();
    update();
}

bool SliceView::addDistance(const Vec3& a, const Vec3& b) {
    if (!volume_) return false;
    SliceMeasurement m;
    m.kind = SliceTool::Distance;
    m.plane = axis_;
    m.a = a, m.b = b;
    try {
        m.distance_mm = distanceMm(a, b);
    } catch (const InputError&) {
        return false;
    }
    if (!(m.distance_mm > 0)) return false;
    measurements_.push_back(m);
    emit measurementsChanged();
    update();
    return true;
}

bool SliceView::addEllipse(const Vec3& centre, const Vec3& corner) {
    if (!volume_) return false;
    SliceMeasurement m;
    m.kind = SliceTool::Ellipse;
    m.plane = axis_;
    m.a = centre, m.b = corner;
    const Vec3 d = sub3(corner, centre);
    m.roi = {axis_, centre, std::abs(dot3(d, geometry_.right)), std::abs(dot3(d, geometry_.down))};
    try {
        m.stats = ellipseRoiStats(*volume_, m.roi);
    } catch (const InputError&) {
        return false;  // empty, or outside the volume
    }
    measurements_.push_back(m);
    emit measurementsChanged();
    update();
    return true;
}

QString SliceView::valueUnit() const { return volume_ ? QString(sliceValueUnit(*volume_)) : QString(); }

QString SliceView::slicePositionText() const {
    if (!volume_ || image_.isNull()) return {};
    const Vec3& n = geometry_.normal;
    const double pos = dot3(geometry_.centre_lps, n);
    const std::string letter = orientationLabel(pos >= 0 ? n : Vec3{-n[0], -n[1], -n[2]});
    return QString("%1 %2 mm · %3 mm slice")
        .arg(QString::fromStdString(letter))
        .arg(std::abs(pos), 0, 'f', 1)
        .arg(sliceStack(*volume_, axis_).step_mm, 0, 'f', 2);
}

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

QRectF SliceView::viewport() const {
    // Margins for the edge letters, so they never cover the image: above and below, a line for the
    // letter and one for the title or the window/level text beside it.
    const double fh = fontMetrics().height();
    const double mx = fontMetrics().horizontalAdvance("MMM") + 8, my = 2 * fh + 8;
    return QRectF(mx, my, std::max(1.0, width() - 2 * mx), std::max(1.0, height() - 2 * my));
}

QRectF SliceView::shownRect() const { return viewport().intersected(imageRect()); }

QRectF SliceView::fitRect() const {
    if (image_.isNull()) return {};
    const QRectF vp = viewport();
    const double w = vp.width(), h = vp.height();
    const double s = std::min(w / image_.width(), h / image_.height());
    return {(width() - image_.width() * s) / 2, (height() - image_.height() * s) / 2, image_.width() * s,
            image_.height() * s};
}

QRectF SliceView::imageRect() const {
    const QRectF f = fitRect();
    if (f.isNull()) return f;
    const QSizeF size = f.size() * zoom_;
    return {f.center() + pan_ - QPointF(size.width() / 2, size.height() / 2), size};
}

QPointF SliceView::widgetPoint(const Vec3& p) const {
    const QRectF r = imageRect();
    if (r.isNull()) return {};
    const auto ip = geometry_.imagePoint(p);
    return {r.left() + ip[0] * r.width() / geometry_.width, r.top() + ip[1] * r.height() / geometry_.height};
}

Vec3 SliceView::patientPoint(const QPointF& w) const {
    const QRectF r = imageRect();
    if (r.isNull()) return {};
    return geometry_.patientPoint((w.x() - r.left()) * geometry_.width / r.width(),
                                  (w.y() - r.top()) * geometry_.height / r.height());
}

bool SliceView::onSlice(const Vec3& p) const {
    if (!volume_) return false;
    const double off = std::abs(dot3(sub3(p, geometry_.centre_lps), geometry_.normal));
    return off <= 0.5 * sliceStack(*volume_, axis_).step_mm + 1e-6;
}

void SliceView::updateReadout(const QPointF& w) {
    const QString before = readout_;
    readout_.clear();
    if (volume_ && !image_.isNull() && shownRect().contains(w)) {
        const Vec3 p = patientPoint(w);
        QString value = tr("outside the volume");
        if (const auto v = sampleVolume(*volume_, p))
            value = volume_->values_hu ? QString("%1 HU").arg(*v, 0, 'f', 0)
                                       : QString("value %1 %2").arg(*v, 0, 'g', 6).arg(valueUnit());
        readout_ = QString("LPS (%1, %2, %3) mm  %4").arg(p[0], 0, 'f', 1).arg(p[1], 0, 'f', 1).arg(p[2], 0, 'f', 1).arg(value);
    }
    if (readout_ != before) update();
}

void SliceView::paintMeasurement(QPainter& p, const SliceMeasurement& m, bool pending, bool labels) const {
    const QRectF r = imageRect();
    const double scale = r.width() / geometry_.width / geometry_.pixel_mm;  // widget px per mm
    p.setBrush(Qt::NoBrush);
    if (m.kind == SliceTool::Distance) {
        const QPointF a = widgetPoint(m.a), b = widgetPoint(m.b);
        if (!labels) {
            p.setPen(QPen(kDistanceColour, 2));
            p.drawLine(a, b);
            p.drawEllipse(a, 3, 3);
            p.drawEllipse(b, 3, 3);
            return;
        }
        const double d = pending ? std::hypot(m.a[0] - m.b[0], m.a[1] - m.b[1], m.a[2] - m.b[2]) : m.distance_mm;
        outlinedText(p, (a + b) / 2 + QPointF(6, -6), QString("%1 mm").arg(d, 0, 'f', 1), kDistanceColour);
        return;
    }
    const QPointF c = widgetPoint(m.a);
    const Vec3 d = sub3(m.b, m.a);
    const double rx = std::abs(dot3(d, geometry_.right)) * scale, ry = std::abs(dot3(d, geometry_.down)) * scale;
    if (!labels) {
        p.setPen(QPen(kRoiColour, 2));
        p.drawEllipse(c, rx, ry);
        return;
    }
    if (pending) return;
    const QString unit = valueUnit() == "HU" ? QString("HU") : QString();
    const QStringList lines{QString("mean %1 %2").arg(m.stats.mean, 0, 'f', 1).arg(unit).trimmed(),
                            QString("SD %1").arg(m.stats.sd, 0, 'f', 1),
                            QString("min %1 max %2").arg(m.stats.min, 0, 'f', 0).arg(m.stats.max, 0, 'f', 0),
                            QString("%1 mm²").arg(m.stats.area_mm2, 0, 'f', 1)};
    const double lh = p.fontMetrics().height();
    double tw = 0;
    for (const QString& l : lines) tw = std::max(tw, double(p.fontMetrics().horizontalAdvance(l)));
    // Beside the ellipse on the right, or on the left where the image has no room on the right (the
    // values never cover the orientation letters).
    const double x = c.x() + rx + 6 + tw <= shownRect().right() ? c.x() + rx + 6 : c.x() - rx - 6 - tw;
    for (int i = 0; i < lines.size(); ++i) outlinedText(p, QPointF(x, c.y() - ry + lh * (i + 1)), lines[i], kRoiColour);
}

void SliceView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    // The part of the image shown: all of it at zoom 1, the part inside the letters' margins when
    // zoomed or panned. The letters sit at its edges.
    const QRectF fit = shownRect();
    if (!image_.isNull()) {
        const QRectF target = imageRect();
        p.save();
        p.setClipRect(fit);
        p.setRenderHint(QPainter::SmoothPixmapTransform, true);
        p.drawImage(target, image_);
        // The other two planes' reference lines through the shared point, one pixel wide.
        const QRectF lineArea = fit.intersected(target);
        const QPointF at = widgetPoint(crosshair_);
        for (const ReferenceLine& line : referenceLines(geometry_, crosshair_)) {
            p.setPen(QPen(qcolour(planeColour(line.plane)), 1));
            if (line.vertical) {
                const double x = std::floor(at.x()) + 0.5;
                p.drawLine(QPointF(x, lineArea.top()), QPointF(x, lineArea.bottom()));
            } else {
                const double y = std::floor(at.y()) + 0.5;
                p.drawLine(QPointF(lineArea.left(), y), QPointF(lineArea.right(), y));
            }
        }
        if (cropBox_) {
            // The crop box's extent where this plane crosses it: the box and the planes are both
            // aligned with the patient axes, so it is the rectangle of its corners' projections.
            const Vec3& n = geometry_.normal;
            const double plane = n[0] * geometry_.centre_lps[0] + n[1] * geometry_.centre_lps[1] + n[2] * geometry_.centre_lps[2];
            double lo = 1e300, hi = -1e300, x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
            for (int corner = 0; corner < 8; ++corner) {
                const Vec3 c{(corner & 1 ? cropBox_->hi : cropBox_->lo)[0], (corner & 2 ? cropBox_->hi : cropBox_->lo)[1],
                             (corner & 4 ? cropBox_->hi : cropBox_->lo)[2]};
                const double along = n[0] * c[0] + n[1] * c[1] + n[2] * c[2];
                lo = std::min(lo, along);
                hi = std::max(hi, along);
                const QPointF w = widgetPoint(c);
                x0 = std::min(x0, w.x());
                x1 = std::max(x1, w.x());
                y0 = std::min(y0, w.y());
                y1 = std::max(y1, w.y());
            }
            if (plane >= lo && plane <= hi) {
                p.setPen(QPen(QColor(230, 80, 230), 1, Qt::DashLine));  // magenta: no plane's nor the ROIs' colour
                p.drawRect(QRectF(QPointF(x0, y0), QPointF(x1, y1)));
            }
        }
        p.setRenderHint(QPainter::Antialiasing, true);
        for (const auto& m : measurements_)
            if (onSlice(m.a)) paintMeasurement(p, m, false, false);
        if (pending_) paintMeasurement(p, *pending_, true, false);
        p.restore();
        // Their values may run into the margins (never cut off at the image's edge).
        p.save();
        p.setRenderHint(QPainter::Antialiasing, true);
        for (const auto& m : measurements_)
            if (onSlice(m.a) && fit.intersects(QRectF(widgetPoint(m.a), QSizeF(1, 1)))) paintMeasurement(p, m, false, true);
        if (pending_) paintMeasurement(p, *pending_, true, true);
        p.restore();
        // The orientation letters, centred on each edge of the image.
        p.setPen(QColor(255, 220, 64));
        QFont f = p.font();
        f.setBold(true);
        p.setFont(f);
        const QFontMetrics fm(f);
        const EdgeLabels& l = geometry_.labels;
        const double gap = 3;
        p.drawText(QRectF(fit.left(), fit.top() - fm.height() - gap, fit.width(), fm.height()), Qt::AlignCenter,
                   QString::fromStdString(l.top));
        p.drawText(QRectF(fit.left(), fit.bottom() + gap, fit.width(), fm.height()), Qt::AlignCenter,
                   QString::fromStdString(l.bottom));
        const double lw = fm.horizontalAdvance("MMM");
        p.drawText(QRectF(fit.left() - lw - gap, fit.center().y() - fm.height() / 2.0, lw, fm.height()),
                   Qt::AlignRight | Qt::AlignVCenter, QString::fromStdString(l.left));
        p.drawText(QRectF(fit.right() + gap, fit.center().y() - fm.height() / 2.0, lw, fm.height()),
                   Qt::AlignLeft | Qt::AlignVCenter, QString::fromStdString(l.right));
    }
    p.setPen(QColor(230, 200, 80));
    p.setFont(font());
    if (stale_) {
        p.drawText(rect(), Qt::AlignCenter, staleNote_);
        return;
    }
    const int n = volume_ ? sliceCount(*volume_, axis_) : 0;
    const QRect text = rect().adjusted(6, 4, -6, -4);
    QString title = QString("%1  %2/%3").arg(QString(toString(axis_)).toUpper()).arg(index_ + 1).arg(n);
    if (volume_) title += "  " + slicePositionText();
    p.drawText(text, Qt::AlignLeft | Qt::AlignTop, title);
    if (zoom_ != 1) p.drawText(text, Qt::AlignRight | Qt::AlignTop, QString("×%1").arg(zoom_, 0, 'f', 2));
    if (volume_) {
        p.drawText(text, Qt::AlignLeft | Qt::AlignBottom,
                   QString("W %1  L %2 %3").arg(wl_.window, 0, 'f', 0).arg(wl_.level, 0, 'f', 0).arg(valueUnit()));
        p.drawText(text, Qt::AlignRight | Qt::AlignBottom, readout_);
    }
}

void SliceView::wheelEvent(QWheelEvent* e) {
    // Some platforms turn Shift+wheel into a horizontal wheel.
    const int delta = e->angleDelta().y() != 0 ? e->angleDelta().y() : e->angleDelta().x();
    if (delta == 0) return;
    const int sign = delta > 0 ? 1 : -1;
    if (e->modifiers() & Qt::ControlModifier) {
        // Zoom about the cursor: the image point under it stays under it.
        const QPointF w = e->position();
        const QRectF before = imageRect();
        if (before.isNull()) return;
        const QPointF rel((w.x() - before.left()) / before.width(), (w.y() - before.top()) / before.height());
        setZoom(zoom_ * (sign > 0 ? 1.25 : 0.8));
        const QRectF after = imageRect();
        pan_ += w - QPointF(after.left() + rel.x() * after.width(), after.top() + rel.y() * after.height());
        update();
        return;
    }
    setSlice(index_ + sign * (e->modifiers() & Qt::ShiftModifier ? kFastStep : 1));
}

void SliceView::keyPressEvent(QKeyEvent* e) {
    const int step = e->modifiers() & Qt::ShiftModifier ? kFastStep : 1;
    if (e->key() == Qt::Key_PageUp || e->key() == Qt::Key_Up) setSlice(index_ + step);
    else if (e->key() == Qt::Key_PageDown || e->key() == Qt::Key_Down) setSlice(index_ - step);
    else QWidget::keyPressEvent(e);
}

void SliceView::mousePressEvent(QMouseEvent* e) {
    last_ = e->position();
    drag_ = Drag::None;
    if (image_.isNull()) return;
    if (e->button() == Qt::RightButton) {
        drag_ = Drag::Window;
    } else if (e->button() == Qt::MiddleButton ||
               (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier))) {
        drag_ = Drag::Pan;
    } else if (e->button() == Qt::LeftButton && shownRect().contains(e->position())) {
        const Vec3 p = patientPoint(e->position());
        if (tool_ == SliceTool::Navigate) {
            drag_ = Drag::Point;
            emit pointPicked(p);
        } else {
            drag_ = Drag::Measure;
            SliceMeasurement m;
            m.kind = tool_;
            m.plane = axis_;
            m.a = m.b = p;
            pending_ = m;
        }
    }
}

void SliceView::mouseMoveEvent(QMouseEvent* e) {
    updateReadout(e->position());
    const QPointF d = e->position() - last_;
    last_ = e->position();
    switch (drag_) {
    case Drag::Window: {
        WindowLevel wl = wl_;
        wl.window = std::max(1.0, wl.window * std::exp(0.01 * d.x()));
        wl.level += d.y() * std::max(1.0, wl.window / 200.0);
        setWindowLevel(wl);
        emit windowLevelDragged(wl);
        break;
    }
    case Drag::Pan:
        pan_ += d;
        update();
        break;
    case Drag::Point:
        emit pointPicked(patientPoint(e->position()));
        break;
    case Drag::Measure:
        if (pending_) pending_->b = patientPoint(e->position());
        update();
        break;
    case Drag::None: break;
    }
}

void SliceView::mouseReleaseEvent(QMouseEvent* e) {
    if (drag_ == Drag::Measure && pending_) {
        const SliceMeasurement m = *pending_;
        pending_.reset();
        const Vec3 end = patientPoint(e->position());
        if (m.kind == SliceTool::Distance) addDistance(m.a, end);
        else addEllipse(m.a, end);
        update();
    }
    drag_ = Drag::None;
}

void SliceView::leaveEvent(QEvent*) {
    if (readout_.isEmpty()) return;
    readout_.clear();
    update();
}

}  // namespace hdrvr::viewer
