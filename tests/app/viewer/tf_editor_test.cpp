#include "qt_test_env.h"

#include "app/viewer/tf_editor.h"

#include "hdr/io/profile_json.h"

#include <QApplication>
#include <QMouseEvent>

#include <gtest/gtest.h>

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
