#include "qt_test_env.h"

#include "app/viewer/tf_editor.h"

#include "hdr/io/profile_json.h"

#include <QApplication>
#include <QMouseEvent>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace hdrvr;
using namespace hdrvr::viewer;

namespace {

struct Editor {
    TfEditor ed;
    Editor() {
        ed.resize(600, 300);
        Histogram h;
        h.lo = 0;
        h.hi = 1000;
        h.counts.assign(100, 10);
        ed.setHistogram(h);
        ed.setDisplay(std::make_shared<const DisplayProfile>(
            loadDisplayProfile(std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays" / "hdr-projector-2700.json")));
        TransferFunction tf;
        tf.level.points = {{0, 0}, {500, 300}, {1000, 600}};
        ed.setTransferFunction(tf);
        ed.show();
    }
    void send(QEvent::Type t, QPointF p, Qt::MouseButton b, Qt::MouseButtons bs) {
        QMouseEvent e(t, p, ed.mapToGlobal(p), b, bs, Qt::NoModifier);
        QApplication::sendEvent(&ed, &e);
    }
};

// A CT histogram's range in HU with focus+context on (the budget shown).
void showFocusContext(Editor& e, double budget) {
    Histogram h;
    h.lo = -1024;
    h.hi = 3071;
    h.counts.assign(256, 10);
    e.ed.setHistogram(h);
    e.ed.setOperandUnit("value", "HU");
    e.ed.setContextBudget(budget);
}

// Widget x of HU value `hu` and back, from the plot rectangle alone (linear, the histogram's ends at
// the plot's edges): the mapping a drag is checked against.
double huAt(const TfEditor& ed, double px) {
    const QRectF r = ed.plotRect();
    return -1024 + (px - r.left()) / r.width() * (3071 - -1024);
}
double pxAt(const TfEditor& ed, double hu) {
    const QRectF r = ed.plotRect();
    return r.left() + (hu + 1024) / (3071 - -1024) * r.width();
}

TEST(TfEditor, DraggingAcrossTheHistogramSetsTheFocusRangeInHu) {
    Editor e;
    int drags = 0, done = 0;
    QObject::connect(&e.ed, &TfEditor::focusRangeEdited, [&](bool dragging) { (dragging ? drags : done)++; });
    const QRectF r = e.ed.plotRect();
    const double y = r.top() + 0.1 * r.height();  // clear of the TF's points
    // Without focus+context a drag on the plot is no range.
    e.send(QEvent::MouseButtonPress, QPointF(r.left() + 100, y), Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(r.left() + 200, y), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(r.left() + 200, y), Qt::LeftButton, Qt::NoButton);
    EXPECT_FALSE(e.ed.focusRange());
    EXPECT_EQ(drags + done, 0);

    showFocusContext(e, 300);
    // Right to left: the range is ordered. Rows: pixel → HU from the plot's geometry.
    const double x0 = r.left() + 0.6 * r.width(), x1 = r.left() + 0.25 * r.width();
    e.send(QEvent::MouseButtonPress, QPointF(x0, y), Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(0.5 * (x0 + x1), y), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(x1, y), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(x1, y), Qt::LeftButton, Qt::NoButton);
    ASSERT_TRUE(e.ed.focusRange());
    EXPECT_NEAR(e.ed.focusRange()->lo, huAt(e.ed, x1), 1e-6);
    EXPECT_NEAR(e.ed.focusRange()->hi, huAt(e.ed, x0), 1e-6);
    EXPECT_NEAR(e.ed.focusRange()->lo, -1024 + 0.25 * 4095, 1e-6);  // a quarter of the way: −0.25 HU
    EXPECT_EQ(drags, 2);
    EXPECT_EQ(done, 1);
    EXPECT_EQ(e.ed.transferFunction().level.points.size(), 3u) << "no point was added or moved";

    // The upper edge dragged 40 px right: 40 px of 4095 HU over the plot's width.
    const double hiBefore = e.ed.focusRange()->hi;
    e.send(QEvent::MouseButtonPress, QPointF(pxAt(e.ed, hiBefore) + 2, y), Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(pxAt(e.ed, hiBefore) + 42, y), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(pxAt(e.ed, hiBefore) + 42, y), Qt::LeftButton, Qt::NoButton);
    EXPECT_NEAR(e.ed.focusRange()->hi, huAt(e.ed, pxAt(e.ed, hiBefore) + 42), 1e-6);
    EXPECT_NEAR(e.ed.focusRange()->hi - hiBefore, 42 * 4095 / r.width(), 1e-6);
    EXPECT_NEAR(e.ed.focusRange()->lo, huAt(e.ed, x1), 1e-6) << "the other edge stays";
    // The lower edge dragged past the upper one stops a pixel below it; beyond the plot, at the
    // histogram's end.
    const double hi = e.ed.focusRange()->hi;
    e.send(QEvent::MouseButtonPress, QPointF(x1, y), Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(r.right() + 50, y), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(r.right() + 50, y), Qt::LeftButton, Qt::NoButton);
    EXPECT_NEAR(e.ed.focusRange()->lo, hi - 4095 / r.width(), 1e-6);
    EXPECT_LT(e.ed.focusRange()->lo, e.ed.focusRange()->hi);
    e.send(QEvent::MouseButtonPress, QPointF(r.left() + 10, y), Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(-100, y), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(-100, y), Qt::LeftButton, Qt::NoButton);
    EXPECT_DOUBLE_EQ(e.ed.focusRange()->lo, -1024);
    // A click is not a range: the last one stays.
    const auto kept = e.ed.focusRange();
    e.send(QEvent::MouseButtonPress, QPointF(r.center().x(), y), Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(r.center().x(), y), Qt::LeftButton, Qt::NoButton);
    EXPECT_EQ(e.ed.focusRange(), kept);
}

// The smallest distance from the label rectangle to the curve as drawn: the TF's points in widget
// coordinates joined by straight lines, with the runs to the plot's edges, sampled every 0.25 px.
double distanceToCurve(const TfEditor& ed, const QRectF& label) {
    const auto& pts = ed.transferFunction().level.points;
    const QRectF r = ed.plotRect();
    std::vector<QPointF> poly{QPointF(r.left(), ed.toWidget(pts.front().x, pts.front().y).y())};
    for (const auto& p : pts) poly.push_back(ed.toWidget(p.x, p.y));
    poly.push_back(QPointF(r.right(), poly.back().y()));
    double best = 1e9;
    for (size_t i = 1; i < poly.size(); ++i) {
        const QPointF a = poly[i - 1], b = poly[i];
        const int n = 1 + int(std::hypot(b.x() - a.x(), b.y() - a.y()) * 4);
        for (int k = 0; k <= n; ++k) {
            const QPointF q = a + (b - a) * (double(k) / n);
            const double dx = std::max({label.left() - q.x(), 0.0, q.x() - label.right()});
            const double dy = std::max({label.top() - q.y(), 0.0, q.y() - label.bottom()});
            best = std::min(best, std::hypot(dx, dy));
        }
    }
    return best;
}

TEST(TfEditor, TheBudgetLabelNeverCoversTheCurve) {
    Editor e;
    showFocusContext(e, 300);
    const double top = e.ed.toData(e.ed.plotRect().topLeft()).y();
    struct Row {
        const char* what;
        std::vector<ControlPoint> points;
        bool insidePlot;  // room is left inside the plot
    };
    std::vector<ControlPoint> zigzag{{-1024, 0}, {-1024, top}};  // through every corner of the plot
    for (int i = 1; i < 40; ++i) zigzag.push_back({-1024 + i * 4095.0 / 40, i % 2 ? 0.0 : top});
    zigzag.push_back({3071, top});
    zigzag.push_back({3071, 0});
    const std::vector<Row> rows = {
        {"a ramp", {{-1024, 0}, {3071, top}}, true},
        {"along the budget line", {{-1024, 300}, {3071, 300}}, true},
        {"just above the budget line on the left", {{-1024, 330}, {0, 330}, {3071, top}}, true},
        {"a step at the left edge to the top", {{-1024, 0}, {-900, top}, {3071, top}}, true},
        {"through every corner", zigzag, false},
    };
    for (const Row& row : rows) {
        SCOPED_TRACE(row.what);
        TransferFunction tf;
        tf.level.points = row.points;
        e.ed.setTransferFunction(tf);
        const QRectF label = e.ed.budgetLabelRect();
        ASSERT_FALSE(label.isEmpty());
        ASSERT_TRUE(QRectF(e.ed.rect()).contains(label)) << "on the widget";
        // Clear of the pen (2 px) and of the handles (radius 4.5 px).
        EXPECT_GT(distanceToCurve(e.ed, label), 5.5);
        EXPECT_EQ(e.ed.plotRect().intersects(label), row.insidePlot)
            << "label at " << label.x() << "," << label.y() << " " << label.width() << "×" << label.height();
    }
    // What the test looks at: the focus range, the Otsu marker and the label outside the plot.
    e.ed.setFocusRange(ValueRange{300, 3071});
    e.ed.setOtsuFocus(ValueRange{300, 3071});
    e.ed.grab().save(viewer_test::artifactPath("tf_editor_label_outside.png"));
    TransferFunction ramp;
    ramp.level.points = {{-1024, 0}, {200, 0}, {1200, 0.8 * top}, {3071, top}};
    e.ed.setTransferFunction(ramp);
    e.ed.grab().save(viewer_test::artifactPath("tf_editor_focus_range.png"));
}

TEST(TfEditor, AxisMappingRoundTrips) {
    Editor e;
    const QPointF w = e.ed.toWidget(250, 123);
    const QPointF d = e.ed.toData(w);
    EXPECT_NEAR(d.x(), 250, 1e-9);
    EXPECT_NEAR(d.y(), 123, 1e-9);
    // The top of the axis is the display's JND range (jnd_max − jnd_min).
    const auto profile = loadDisplayProfile(std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays" / "hdr-projector-2700.json");
    EXPECT_NEAR(e.ed.toData(e.ed.plotRect().topLeft()).y(), profile.jndMax().value - profile.jndMin().value, 1e-9);
}

TEST(TfEditor, DraggingAPointStaysBetweenItsNeighboursAndInRange) {
    Editor e;
    int edits = 0, drags = 0;
    QObject::connect(&e.ed, &TfEditor::edited, [&](bool dragging) { (dragging ? drags : edits)++; });
    const QPointF p = e.ed.pointPosition(1);
    e.send(QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
    e.send(QEvent::MouseMove, QPointF(e.ed.width() + 100, -100), Qt::NoButton, Qt::LeftButton);
    e.send(QEvent::MouseButtonRelease, QPointF(e.ed.width() + 100, -100), Qt::LeftButton, Qt::NoButton);
    const auto& pts = e.ed.transferFunction().level.points;
    EXPECT_DOUBLE_EQ(pts[1].x, 1000) << "clamped at the right neighbour";
    EXPECT_NEAR(pts[1].y, e.ed.toData(e.ed.plotRect().topLeft()).y(), 1e-9) << "clamped at the top of the axis";
    EXPECT_EQ(drags, 1);
    EXPECT_EQ(edits, 1);
}

TEST(TfEditor, DoubleClickAddsRightClickRemovesButTwoStay) {
    Editor e;
    const QPointF at = e.ed.toWidget(750, 100);
    e.send(QEvent::MouseButtonDblClick, at, Qt::LeftButton, Qt::LeftButton);
    ASSERT_EQ(e.ed.pointCount(), 4);
    EXPECT_NEAR(e.ed.transferFunction().level.points[2].x, 750, 1e-9);
    for (int i = 0; i < 5; ++i) e.send(QEvent::MouseButtonPress, e.ed.pointPosition(0), Qt::RightButton, Qt::RightButton);
    EXPECT_EQ(e.ed.pointCount(), 2);
}

TEST(TfEditor, ChromaChannelsStartNeutral) {
    Editor e;
    e.ed.setChannel(TfEditor::Channel::AStar);
    ASSERT_TRUE(e.ed.transferFunction().a_star.has_value());
    EXPECT_EQ(e.ed.pointCount(), 2);
    EXPECT_DOUBLE_EQ(e.ed.transferFunction().a_star->points[0].y, 0.0);
    // The a* axis is −100 … 100.
    EXPECT_NEAR(e.ed.toData(e.ed.plotRect().bottomLeft()).y(), -TfEditor::kChromaRange, 1e-9);
    EXPECT_FALSE(e.ed.transferFunction().b_star.has_value());
}

}  // namespace
