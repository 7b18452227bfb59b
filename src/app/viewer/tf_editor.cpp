#include "app/viewer/tf_editor.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

namespace {
constexpr double kLeft = 56, kRight = 64, kTop = 10, kBottom = 28;
constexpr double kHitRadius = 7;

QString luminanceLabel(double cd_m2) {
    if (cd_m2 >= 100) return QString::number(cd_m2, 'f', 0);
    if (cd_m2 >= 1) return QString::number(cd_m2, 'f', 1);
    if (cd_m2 >= 0.01) return QString::number(cd_m2, 'f', 2);
    return QString::number(cd_m2, 'g', 2);
}
}  // namespace

TfEditor::TfEditor(QWidget* parent) : QWidget(parent) {
    setMinimumSize(360, 200);
    setMouseTracking(true);
    setToolTip(tr("Drag a point · double-click: add a point · right-click: remove a point"));
}

void TfEditor::setHistogram(const Histogram& h) {
    histogram_ = h;
    update();
}

void TfEditor::setDisplay(std::shared_ptr<const DisplayProfile> profile) {
    profile_ = std::move(profile);
    update();
}

void TfEditor::setTransferFunction(const TransferFunction& tf) {
    tf_ = tf;
    dragIndex_ = -1;
    update();
}

void TfEditor::setChannel(Channel c) {
    channel_ = c;
    if (c != Channel::Level) {
        // A chroma channel that does not exist yet starts neutral (a* = b* = 0) over the histogram range.
        auto& opt = c == Channel::AStar ? tf_.a_star : tf_.b_star;
        if (!opt) {
            opt = PiecewiseLinear{};
            opt->points = {{histogram_.lo, 0}, {histogram_.hi, 0}};
        }
    }
    dragIndex_ = -1;
    update();
}

void TfEditor::setContextBudget(std::optional<double> b) {
    budget_ = b;
    update();
}

PiecewiseLinear* TfEditor::curve() {
    switch (channel_) {
    case Channel::Level: return &tf_.level;
    case Channel::AStar: return tf_.a_star ? &*tf_.a_star : nullptr;
    case Channel::BStar: return tf_.b_star ? &*tf_.b_star : nullptr;
    }
    return nullptr;
}
const PiecewiseLinear* TfEditor::curve() const { return const_cast<TfEditor*>(this)->curve(); }

double TfEditor::yMin() const { return channel_ == Channel::Level ? 0.0 : -kChromaRange; }
double TfEditor::yMax() const {
    if (channel_ != Channel::Level) return kChromaRange;
    return profile_ ? profile_->jndMax().value - profile_->jndMin().value : 1.0;
}

QRectF TfEditor::plotRect() const {
    return QRectF(kLeft, kTop, std::max(10.0, width() - kLeft - kRight), std::max(10.0, height() - kTop - kBottom));
}

QPointF TfEditor::toWidget(double x, double y) const {
    const QRectF r = plotRect();
    const double lo = histogram_.lo, hi = histogram_.hi > histogram_.lo ? histogram_.hi : histogram_.lo + 1;
    const double u = (x - lo) / (hi - lo), v = (y - yMin()) / (yMax() - yMin());
    return {r.left() + u * r.width(), r.bottom() - v * r.height()};
}

QPointF TfEditor::toData(QPointF p) const {
    const QRectF r = plotRect();
    const double lo = histogram_.lo, hi = histogram_.hi > histogram_.lo ? histogram_.hi : histogram_.lo + 1;
    const double u = (p.x() - r.left()) / r.width(), v = (r.bottom() - p.y()) / r.height();
    return {lo + u * (hi - lo), yMin() + v * (yMax() - yMin())};
}

int TfEditor::pointCount() const {
    const auto* c = curve();
    return c ? static_cast<int>(c->points.size()) : 0;
}

QPointF TfEditor::pointPosition(int i) const {
    const auto* c = curve();
    if (!c || i < 0 || i >= int(c->points.size())) return {};
    return toWidget(c->points[i].x, c->points[i].y);
}

int TfEditor::hit(QPointF pos) const {
    const auto* c = curve();
    if (!c) return -1;
    int best = -1;
    double bestD = kHitRadius;
    for (int i = 0; i < int(c->points.size()); ++i) {
        const QPointF d = pointPosition(i) - pos;
        const double dist = std::hypot(d.x(), d.y());
        if (dist <= bestD) {
            bestD = dist;
            best = i;
        }
    }
    return best;
}

void TfEditor::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing, true);
    p.fillRect(rect(), QColor(34, 36, 40));
    const QRectF r = plotRect();
    p.fillRect(r, QColor(22, 23, 26));

    // Histogram, log counts: bar height ∝ log(1 + count) / log(1 + max count).
    if (!histogram_.counts.empty()) {
        std::uint64_t top = 1;
        for (auto c : histogram_.counts) top = std::max(top, c);
        const double n = double(histogram_.counts.size()), lt = std::log1p(double(top));
        QPainterPath bars;
        bars.moveTo(r.bottomLeft());
        for (size_t i = 0; i < histogram_.counts.size(); ++i) {
            const double h = std::log1p(double(histogram_.counts[i])) / lt * r.height();
            const double x0 = r.left() + r.width() * double(i) / n, x1 = r.left() + r.width() * double(i + 1) / n;
            bars.lineTo(x0, r.bottom() - h);
            bars.lineTo(x1, r.bottom() - h);
        }
        bars.lineTo(r.bottomRight());
        bars.closeSubpath();
        p.fillPath(bars, QColor(85, 88, 96));
    }

    // Axes: JND levels on the left, the display's luminance at those levels on the right.
    QFont small = font();
    small.setPointSizeF(small.pointSizeF() * 0.85);
    p.setFont(small);
    const QFontMetricsF fm(small);
    const double span = yMax() - yMin();
    double step = std::pow(10.0, std::floor(std::log10(span / 4)));
    if (span / step > 10) step *= 2.5;
    if (span / step > 10) step *= 2;
    for (double y = std::ceil(yMin() / step) * step; y <= yMax() + 1e-9; y += step) {
        const double wy = toWidget(histogram_.lo, y).y();
        p.setPen(QPen(QColor(60, 62, 68), 1));
        p.drawLine(QPointF(r.left(), wy), QPointF(r.right(), wy));
        p.setPen(QColor(190, 190, 190));
        p.drawText(QRectF(0, wy - 8, kLeft - 6, 16), Qt::AlignRight | Qt::AlignVCenter, QString::number(y, 'f', 0));
        if (channel_ == Channel::Level && profile_)
            p.drawText(QRectF(r.right() + 6, wy - 8, kRight - 6, 16), Qt::AlignLeft | Qt::AlignVCenter,
                       luminanceLabel(profile_->luminanceAtLevel(y).cd_m2));
    }
    p.setPen(QColor(190, 190, 190));
    p.drawText(QRectF(r.left(), r.bottom() + 4, r.width(), 14), Qt::AlignLeft,
               QString::number(histogram_.lo, 'g', 4));
    p.drawText(QRectF(r.left(), r.bottom() + 4, r.width(), 14), Qt::AlignRight,
               QString::number(histogram_.hi, 'g', 4));
    p.drawText(QRectF(r.left(), r.bottom() + 4, r.width(), 14), Qt::AlignHCenter,
               QString::fromUtf8(channel_ == Channel::Level ? "operand → JND above black   (right: cd/m²)"
                                 : channel_ == Channel::AStar ? "operand → a*" : "operand → b*"));
    p.save();
    p.translate(12, r.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-r.height() / 2, -10, r.height(), 14), Qt::AlignCenter,
               channel_ == Channel::Level ? tr("JND") : (channel_ == Channel::AStar ? "a*" : "b*"));
    p.restore();

    // Context budget band (focus+context, paper §4).
    if (budget_ && channel_ == Channel::Level) {
        const double wy = toWidget(histogram_.lo, *budget_).y();
        p.fillRect(QRectF(r.left(), wy, r.width(), r.bottom() - wy), QColor(230, 140, 40, 40));
        p.setPen(QPen(QColor(230, 140, 40), 1, Qt::DashLine));
        p.drawLine(QPointF(r.left(), wy), QPointF(r.right(), wy));
        p.drawText(QRectF(r.left() + 4, wy - 16, 220, 14), Qt::AlignLeft,
                   tr("context budget %1 JND").arg(*budget_, 0, 'f', 0));
    }

    // Other channels faintly, the edited one on top.
    auto drawCurve = [&](const PiecewiseLinear& c, QColor colour, double lo, double hi, bool handles) {
        if (c.points.empty()) return;
        auto map = [&](const ControlPoint& q) {
            const double v = (q.y - lo) / (hi - lo);
            const QPointF w = toWidget(q.x, 0);
            return QPointF(w.x(), r.bottom() - v * r.height());
        };
        QPainterPath path;
        path.moveTo(r.left(), map(c.points.front()).y());
        for (const auto& q : c.points) path.lineTo(map(q));
        path.lineTo(r.right(), map(c.points.back()).y());
        p.setPen(QPen(colour, handles ? 2 : 1));
        p.drawPath(path);
        if (handles)
            for (size_t i = 0; i < c.points.size(); ++i) {
                p.setBrush(int(i) == dragIndex_ ? QColor(255, 255, 255) : colour);
                p.setPen(QPen(Qt::black, 1));
                p.drawEllipse(map(c.points[i]), 4.5, 4.5);
            }
    };
    const double levelMax = profile_ ? profile_->jndMax().value - profile_->jndMin().value : 1.0;
    p.save();
    p.setClipRect(r.adjusted(-6, -6, 6, 6));
    if (channel_ != Channel::Level) drawCurve(tf_.level, QColor(80, 140, 220, 110), 0, levelMax, false);
    if (tf_.a_star && channel_ != Channel::AStar)
        drawCurve(*tf_.a_star, QColor(220, 80, 110, channel_ == Channel::Level ? 90 : 110), -kChromaRange, kChromaRange, false);
    if (tf_.b_star && channel_ != Channel::BStar)
        drawCurve(*tf_.b_star, QColor(220, 200, 60, channel_ == Channel::Level ? 90 : 110), -kChromaRange, kChromaRange, false);
    if (const auto* c = curve()) {
        const QColor colour = channel_ == Channel::Level ? QColor(90, 160, 240)
                              : channel_ == Channel::AStar ? QColor(235, 90, 120) : QColor(235, 210, 70);
        drawCurve(*c, colour, yMin(), yMax(), true);
    }
    p.restore();
    p.setPen(QColor(90, 92, 100));
    p.setBrush(Qt::NoBrush);
    p.drawRect(r);
}

void TfEditor::mousePressEvent(QMouseEvent* e) {
    auto* c = curve();
    if (!c) return;
    const int i = hit(e->position());
    if (e->button() == Qt::RightButton) {
        if (i >= 0 && c->points.size() > 2) {
            c->points.erase(c->points.begin() + i);
            update();
            emit edited(false);
        }
        return;
    }
    if (e->button() == Qt::LeftButton) {
        dragIndex_ = i;
        update();
    }
}

void TfEditor::mouseMoveEvent(QMouseEvent* e) {
    auto* c = curve();
    if (!c || dragIndex_ < 0 || !(e->buttons() & Qt::LeftButton)) return;
    QPointF d = toData(e->position());
    auto& pts = c->points;
    // x stays between the neighbours (equal x is a step), y within the axis.
    const double lo = dragIndex_ > 0 ? pts[dragIndex_ - 1].x : histogram_.lo;
    const double hi = dragIndex_ + 1 < int(pts.size()) ? pts[dragIndex_ + 1].x : histogram_.hi;
    pts[dragIndex_].x = std::clamp(d.x(), std::min(lo, hi), std::max(lo, hi));
    pts[dragIndex_].y = std::clamp(d.y(), yMin(), yMax());
    update();
    emit edited(true);
}

void TfEditor::mouseReleaseEvent(QMouseEvent*) {
    if (dragIndex_ >= 0) {
        dragIndex_ = -1;
        update();
        emit edited(false);
    }
}

void TfEditor::mouseDoubleClickEvent(QMouseEvent* e) {
    auto* c = curve();
    if (!c || !plotRect().contains(e->position())) return;
    const QPointF d = toData(e->position());
    ControlPoint q{d.x(), std::clamp(d.y(), yMin(), yMax())};
    auto it = std::upper_bound(c->points.begin(), c->points.end(), q.x,
                               [](double x, const ControlPoint& a) { return x < a.x; });
    c->points.insert(it, q);
    update();
    emit edited(false);
}

}  // namespace hdrvr::viewer
