#include "app/viewer/tf_editor.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

namespace {
// kTop leaves a strip above the plot for the Otsu marker's label and, where the curve leaves no room
// inside the plot, the context budget's label.
constexpr double kLeft = 56, kRight = 64, kTop = 28, kBottom = 28;
constexpr double kHitRadius = 7;
// How far a label keeps from the curve's centre line: half the pen (2 px) and a handle's radius (4.5 px)
// with a pixel to spare.
constexpr double kLabelClearance = 6.5;
const QColor kBudgetColour(230, 140, 40), kFocusColour(90, 200, 255), kOtsuColour(120, 230, 160);

QFont smallFont(const QWidget& w) {
    QFont f = w.font();
    f.setPointSizeF(f.pointSizeF() * 0.85);
    return f;
}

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
    setToolTip(tr("Drag a point · double-click: add a point · right-click: remove a point\n"
                  "With focus+context: drag across the histogram to choose the focus range, or drag its edges"));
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

void TfEditor::setFocusRange(std::optional<ValueRange> range) {
    focusRange_ = range;
    update();
}

void TfEditor::setOtsuFocus(std::optional<ValueRange> range) {
    otsuFocus_ = range;
    update();
}

void TfEditor::setOperandUnit(const QString& name, const QString& unit) {
    operandName_ = name;
    operandUnit_ = unit;
    update();
}

QString TfEditor::axisNumber(double x) const {
    const QString n = QString::number(x, 'g', 4);
    return operandUnit_.isEmpty() ? n : n + " " + operandUnit_;
}

QPainterPath TfEditor::curvePath(const PiecewiseLinear& c, double lo, double hi) const {
    QPainterPath path;
    if (c.points.empty()) return path;
    const QRectF r = plotRect();
    auto map = [&](const ControlPoint& q) {
        const double v = (q.y - lo) / (hi - lo);
        const QPointF w = toWidget(q.x, 0);
        return QPointF(w.x(), r.bottom() - v * r.height());
    };
    path.moveTo(r.left(), map(c.points.front()).y());
    for (const auto& q : c.points) path.lineTo(map(q));
    path.lineTo(r.right(), map(c.points.back()).y());
    return path;
}

QPainterPath TfEditor::curvePath() const {
    const auto* c = curve();
    return c ? curvePath(*c, yMin(), yMax()) : QPainterPath();
}

QString TfEditor::budgetLabelText() const { return tr("context budget %1 JND").arg(budget_.value_or(0), 0, 'f', 0); }

QRectF TfEditor::otsuLabelRect() const {
    if (!otsuFocus_ || !budget_ || channel_ != Channel::Level) return {};
    const QFontMetricsF fm(smallFont(*this));
    const QRectF r = plotRect();
    const double x = std::clamp(toWidget(otsuFocus_->lo, 0).x(), r.left(), r.right());
    const QSizeF size(fm.horizontalAdvance(tr("Otsu %1").arg(axisNumber(otsuFocus_->lo))) + 6, fm.height());
    // Right of the marker's triangle, or left of it where the plot's right edge is near.
    const double left = x + 6 + size.width() <= r.right() ? x + 6 : x - 6 - size.width();
    return QRectF(QPointF(left, r.top() - size.height() - 4), size);
}

QRectF TfEditor::budgetLabelRect() const {
    if (!budget_ || channel_ != Channel::Level) return {};
    const QRectF r = plotRect();
    const QFontMetricsF fm(smallFont(*this));
    const double w = fm.horizontalAdvance(budgetLabelText()) + 8, h = fm.height() + 2;
    const double wy = toWidget(histogram_.lo, *budget_).y();
    const double left = r.left() + 4, right = r.right() - 4 - w;
    const QRectF candidates[] = {
        {left, wy - h - 2, w, h},  {right, wy - h - 2, w, h},             // above the budget line
        {left, wy + 2, w, h},      {right, wy + 2, w, h},                 // in the band, below it
        {left, r.top() + 2, w, h}, {right, r.top() + 2, w, h},            // the plot's top corners
        {left, r.bottom() - h - 2, w, h}, {right, r.bottom() - h - 2, w, h}};  // its bottom corners
    // The curve as drawn (clipped as paintEvent clips it), widened by the clearance on both sides.
    QPainterPathStroker stroker;
    stroker.setWidth(2 * kLabelClearance);
    QPainterPath clip;
    clip.addRect(r.adjusted(-6, -6, 6, 6));
    const QPainterPath taken = stroker.createStroke(curvePath()).intersected(clip);
    for (const QRectF& c : candidates)
        if (r.contains(c) && !taken.intersects(c)) return c;
    // No room inside: above the plot (the curve's highest level is the plot's top edge), clear of
    // it and of the Otsu label.
    QRectF above(r.right() - w, r.top() - kLabelClearance - 1 - h, w, h);
    if (above.intersects(otsuLabelRect())) above.moveLeft(r.left());
    if (above.intersects(otsuLabelRect())) above.moveLeft(otsuLabelRect().right() + 8);
    return above;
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
    const QFont small = smallFont(*this);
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
    p.drawText(QRectF(r.left(), r.bottom() + 4, r.width(), 14), Qt::AlignLeft, axisNumber(histogram_.lo));
    p.drawText(QRectF(r.left(), r.bottom() + 4, r.width(), 14), Qt::AlignRight, axisNumber(histogram_.hi));
    const QString operand = operandUnit_.isEmpty() ? operandName_ : tr("%1 (%2)").arg(operandName_, operandUnit_);
    p.drawText(QRectF(r.left(), r.bottom() + 4, r.width(), 14), Qt::AlignHCenter,
               channel_ == Channel::Level    ? tr("%1 → JND above black   (right: cd/m²)").arg(operand)
               : channel_ == Channel::AStar ? tr("%1 → a*").arg(operand) : tr("%1 → b*").arg(operand));
    p.save();
    p.translate(12, r.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-r.height() / 2, -10, r.height(), 14), Qt::AlignCenter,
               channel_ == Channel::Level ? tr("JND") : (channel_ == Channel::AStar ? "a*" : "b*"));
    p.restore();

    // Context budget band (focus+context, paper §4), the focus range over the histogram and the
    // Otsu suggestion's marker.
    if (budget_ && channel_ == Channel::Level) {
        const double wy = toWidget(histogram_.lo, *budget_).y();
        p.fillRect(QRectF(r.left(), wy, r.width(), r.bottom() - wy), QColor(230, 140, 40, 40));
        p.setPen(QPen(kBudgetColour, 1, Qt::DashLine));
        p.drawLine(QPointF(r.left(), wy), QPointF(r.right(), wy));
        if (focusRange_) {
            const double x0 = std::clamp(toWidget(focusRange_->lo, 0).x(), r.left(), r.right());
            const double x1 = std::clamp(toWidget(focusRange_->hi, 0).x(), r.left(), r.right());
            QColor fill = kFocusColour;
            fill.setAlpha(38);
            p.fillRect(QRectF(x0, r.top(), x1 - x0, r.height()), fill);
            p.setPen(QPen(kFocusColour, 1.5));
            for (double x : {x0, x1}) {
                p.drawLine(QPointF(x, r.top()), QPointF(x, r.bottom()));
                p.fillRect(QRectF(x - 3, r.bottom() - 14, 6, 14), kFocusColour);  // the edge's handle
            }
        }
        if (otsuFocus_) {
            const double x = std::clamp(toWidget(otsuFocus_->lo, 0).x(), r.left(), r.right());
            p.setPen(QPen(kOtsuColour, 1, Qt::DotLine));
            p.drawLine(QPointF(x, r.top()), QPointF(x, r.bottom()));
            QPolygonF tri;
            tri << QPointF(x - 5, r.top() - 9) << QPointF(x + 5, r.top() - 9) << QPointF(x, r.top() - 1);
            p.setPen(Qt::NoPen);
            p.setBrush(kOtsuColour);
            p.drawPolygon(tri);
            p.setBrush(Qt::NoBrush);
            p.setPen(kOtsuColour);
            p.drawText(otsuLabelRect(), Qt::AlignLeft | Qt::AlignVCenter, tr("Otsu %1").arg(axisNumber(otsuFocus_->lo)));
        }
    }

    // Other channels faintly, the edited one on top.
    auto drawCurve = [&](const PiecewiseLinear& c, QColor colour, double lo, double hi, bool handles) {
        if (c.points.empty()) return;
        auto map = [&](const ControlPoint& q) {
            const double v = (q.y - lo) / (hi - lo);
            const QPointF w = toWidget(q.x, 0);
            return QPointF(w.x(), r.bottom() - v * r.height());
        };
        p.setPen(QPen(colour, handles ? 2 : 1));
        p.drawPath(curvePath(c, lo, hi));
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
    // The budget's label last, where budgetLabelRect found room (over the curve's plot it never is).
    if (budget_ && channel_ == Channel::Level) {
        const QRectF label = budgetLabelRect();
        p.fillRect(label, QColor(22, 23, 26, 200));
        p.setPen(kBudgetColour);
        p.drawText(label.adjusted(4, 0, 0, 0), Qt::AlignLeft | Qt::AlignVCenter, budgetLabelText());
    }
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
        rangeDrag_ = RangeDrag::None;
        rangeMoved_ = false;
        if (i < 0 && budget_ && channel_ == Channel::Level && plotRect().contains(e->position())) {
            // The focus range: at an edge that edge moves, elsewhere a new range is spanned.
            const double px = e->position().x();
            if (focusRange_ && std::abs(toWidget(focusRange_->lo, 0).x() - px) <= kHitRadius) rangeDrag_ = RangeDrag::Lo;
            else if (focusRange_ && std::abs(toWidget(focusRange_->hi, 0).x() - px) <= kHitRadius) rangeDrag_ = RangeDrag::Hi;
            else {
                rangeDrag_ = RangeDrag::Span;
                rangeAnchor_ = std::clamp(toData(e->position()).x(), histogram_.lo, histogram_.hi);
            }
        }
        update();
    }
}

void TfEditor::mouseMoveEvent(QMouseEvent* e) {
    if (rangeDrag_ != RangeDrag::None && (e->buttons() & Qt::LeftButton)) {
        const double x = std::clamp(toData(e->position()).x(), histogram_.lo, histogram_.hi);
        // The narrowest range: a pixel of the plot (a click is not a range).
        const double onePixel = (histogram_.hi - histogram_.lo) / plotRect().width();
        std::optional<ValueRange> next = focusRange_;
        if (rangeDrag_ == RangeDrag::Span) {
            if (std::abs(x - rangeAnchor_) >= 3 * onePixel) next = ValueRange{std::min(x, rangeAnchor_), std::max(x, rangeAnchor_)};
        } else if (rangeDrag_ == RangeDrag::Lo) {
            next->lo = std::min(x, focusRange_->hi - onePixel);
        } else {
            next->hi = std::max(x, focusRange_->lo + onePixel);
        }
        if (next != focusRange_) {
            focusRange_ = next;
            rangeMoved_ = true;
            update();
            emit focusRangeEdited(true);
        }
        return;
    }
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
    if (rangeDrag_ != RangeDrag::None) {
        rangeDrag_ = RangeDrag::None;
        if (rangeMoved_) emit focusRangeEdited(false);
        rangeMoved_ = false;
    }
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
