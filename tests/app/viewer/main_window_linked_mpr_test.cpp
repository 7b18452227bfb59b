// Linked MPR and measurements in the real main window under Xvfb, on a head phantom series written
// for the purpose (1.5 × 1.5 × 2.5 mm voxels): a click in one slice view moves the other two planes
// (read back from the pixels of the reference lines each view draws), the cursor readout over
// regions whose HU the phantom's specification fixes (white matter 28 HU, CSF 5 HU), a distance
// between known points and an elliptical ROI across the left lateral ventricle (mean and SD of the
// two-value mixture, from the area fraction computed here from the specification), all made with the
// mouse and read back from the measurements panel; zoom, pan, slice steps; the measurements saved
// with the preview PNG and cleared with a new study. Last, the GE head with a distance and an ROI for
// the README's screenshot (skipped when the shared data are absent).
#include "qt_test_env.h"

#include "app/viewer/main_window.h"
#include "app/viewer/slice_view.h"
#include "app/viewer/volume_import.h"

#include "dicom/head_phantom.h"
#include "support/phantom_regions.h"
#include "render/mpr.h"

#include <QAction>
#include <QApplication>
#include <QImage>
#include <QKeyEvent>
#include <QListWidget>
#include <QMouseEvent>
#include <QRegularExpression>
#include <QSettings>
#include <QWheelEvent>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitForFullRender;
namespace fs = std::filesystem;

namespace {

constexpr double kWhite = hdrvr::test::kWhiteMatterHu, kCsf = hdrvr::test::kCsfHu;
using hdrvr::test::ellipseFractionOfDisc;

void mouse(QWidget* w, QEvent::Type type, const QPointF& pos, Qt::MouseButton button, Qt::MouseButtons buttons,
           Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), button, buttons, mods);
    QCoreApplication::sendEvent(w, &e);
}
void drag(QWidget* w, const QPointF& from, const QPointF& to, Qt::MouseButton button = Qt::LeftButton,
          Qt::KeyboardModifiers mods = Qt::NoModifier) {
    mouse(w, QEvent::MouseButtonPress, from, button, button, mods);
    mouse(w, QEvent::MouseMove, (from + to) / 2, Qt::NoButton, button, mods);
    mouse(w, QEvent::MouseMove, to, Qt::NoButton, button, mods);
    mouse(w, QEvent::MouseButtonRelease, to, button, Qt::NoButton, mods);
}
void wheel(QWidget* w, const QPointF& pos, int delta, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QWheelEvent e(pos, w->mapToGlobal(pos), QPoint(), QPoint(0, delta), Qt::NoButton, mods, Qt::NoScrollPhase, false);
    QCoreApplication::sendEvent(w, &e);
}
void key(QWidget* w, int k, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QKeyEvent e(QEvent::KeyPress, k, mods);
    QCoreApplication::sendEvent(w, &e);
}

enum class Hue { Red, Green, Yellow, Orange, Cyan };
bool is(const QColor& c, Hue h) {
    switch (h) {
    case Hue::Red: return c.red() > 200 && c.green() < 100 && c.blue() < 100;
    case Hue::Green: return c.green() > 170 && c.red() < 120 && c.blue() < 120;
    case Hue::Yellow: return c.red() > 200 && c.green() > 180 && c.blue() < 100;
    case Hue::Orange: return c.red() > 200 && c.green() > 110 && c.green() < 180 && c.blue() < 100;
    case Hue::Cyan: return c.blue() > 200 && c.green() > 180 && c.red() < 100;
    }
    return false;
}

// The rendered reference line of one colour: the widget column (vertical) or row (horizontal) inside
// the image with the most pixels of that colour, and how many it has.
struct Line {
    int at = -1, count = 0;
};
Line renderedLine(SliceView* v, Hue h, bool vertical) {
    QCoreApplication::processEvents();
    const QImage g = v->grab().toImage();
    const QRect r = v->imageRect().toAlignedRect().intersected(g.rect());
    Line best;
    const int n = vertical ? r.width() : r.height();
    for (int i = 0; i < n; ++i) {
        int count = 0;
        const int m = vertical ? r.height() : r.width();
        for (int j = 0; j < m; ++j) {
            const int x = vertical ? r.left() + i : r.left() + j, y = vertical ? r.top() + j : r.top() + i;
            count += is(g.pixelColor(x, y), h);
        }
        if (count > best.count) best = {vertical ? r.left() + i : r.top() + i, count};
    }
    return best;
}

int countColour(SliceView* v, Hue h) {
    QCoreApplication::processEvents();
    const QImage g = v->grab().toImage();
    int n = 0;
    for (int y = 0; y < g.height(); ++y)
        for (int x = 0; x < g.width(); ++x) n += is(g.pixelColor(x, y), h);
    return n;
}

double number(const QString& text, const QString& pattern) {
    const auto m = QRegularExpression(pattern).match(text);
    EXPECT_TRUE(m.hasMatch()) << pattern.toStdString() << " in " << text.toStdString();
    return m.hasMatch() ? m.captured(1).toDouble() : NAN;
}

QStringList panelLines(MainWindow& w) {
    QStringList out;
    for (int i = 0; i < w.measurementsList()->count(); ++i) out << w.measurementsList()->item(i)->text();
    return out;
}

void triggerTool(MainWindow& w, const char* name) {
    auto* a = w.findChild<QAction*>(name);
    ASSERT_TRUE(a) << name;
    a->trigger();
}

class LinkedMpr : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        const fs::path dir = fs::path(viewer_test::tempDir().toStdString()) / "linked_phantom";
        dicom::HeadPhantomSpec spec;
        spec.columns = spec.rows = 128, spec.pixel_mm = 1.5;
        spec.slices = 48, spec.slice_mm = 2.5;
        dicom::writeHeadPhantom(dir, spec);
        series_ = new std::shared_ptr<const LoadedSeries>(viewer_test::loadFirstVolume(dir));
    }
    static void TearDownTestSuite() { delete series_; }
    void SetUp() override {
        ASSERT_TRUE(*series_);
        QSettings().clear();
        w = std::make_unique<MainWindow>();
        w->resize(1500, 1000);
        w->setRenderSize(64);
        w->show();
        w->openVolume(*series_);
        ASSERT_TRUE(waitForFullRender(*w));
        QCoreApplication::processEvents();
    }
    void TearDown() override {
        if (w) w->close();
        w.reset();
    }
    const Volume& volume() const { return *(*series_)->volume; }
    SliceView* view(SliceAxis a) const { return w->sliceView(a); }
    std::unique_ptr<MainWindow> w;
    static std::shared_ptr<const LoadedSeries>* series_;
};
std::shared_ptr<const LoadedSeries>* LinkedMpr::series_ = nullptr;

TEST_F(LinkedMpr, AClickInOneViewMovesTheOtherTwoPlanes) {
    SliceView *axial = view(SliceAxis::Axial), *coronal = view(SliceAxis::Coronal), *sagittal = view(SliceAxis::Sagittal);
    w->setCrosshairPoint({0, 0, 30});
    const int corBefore = coronal->slice(), sagBefore = sagittal->slice();
    const Vec3 pBefore = w->crosshairPoint();
    const Line sagLineBefore = renderedLine(coronal, Hue::Yellow, true);
    // Click 25 mm to the patient's left and 35 mm anterior of the centre, on the axial slice shown.
    const double z = axial->geometry().centre_lps[2];
    const Vec3 target{25, -35, z};
    const QPointF at = axial->widgetPoint(target);
    mouse(axial, QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
    mouse(axial, QEvent::MouseButtonRelease, at, Qt::LeftButton, Qt::NoButton);
    const Vec3 p = w->crosshairPoint();
    // Snapped along each normal to the nearest slice: within half a slice (0.75 mm in-plane spacing
    // for L and P here, 1.25 mm for S).
    EXPECT_NEAR(p[0], target[0], 0.76);
    EXPECT_NEAR(p[1], target[1], 0.76);
    EXPECT_NEAR(p[2], z, 1e-6) << "the axial plane stays";
    EXPECT_EQ(coronal->slice(), sliceIndexAt(volume(), SliceAxis::Coronal, target));
    EXPECT_EQ(sagittal->slice(), sliceIndexAt(volume(), SliceAxis::Sagittal, target));
    EXPECT_NE(coronal->slice(), corBefore);
    EXPECT_NE(sagittal->slice(), sagBefore);
    // The planes the other views show pass through the point.
    EXPECT_NEAR(coronal->geometry().centre_lps[1], p[1], 1e-6);
    EXPECT_NEAR(sagittal->geometry().centre_lps[0], p[0], 1e-6);
    // Each view draws the other two planes where the point projects, in their colours: axial red,
    // coronal green, sagittal yellow. Tolerance 1.5 px (the line is drawn on the pixel holding it).
    struct Want {
        SliceView* v;
        Hue hue;
        bool vertical;
    };
    for (const Want& c : {Want{axial, Hue::Yellow, true}, Want{axial, Hue::Green, false}, Want{coronal, Hue::Yellow, true},
                          Want{coronal, Hue::Red, false}, Want{sagittal, Hue::Green, true}, Want{sagittal, Hue::Red, false}}) {
        const Line l = renderedLine(c.v, c.hue, c.vertical);
        const QPointF want = c.v->widgetPoint(p);
        const QRectF r = c.v->imageRect();
        EXPECT_GT(l.count, 0.8 * (c.vertical ? r.height() : r.width())) << toString(c.v->axis());
        EXPECT_NEAR(l.at, c.vertical ? want.x() : want.y(), 1.5) << toString(c.v->axis()) << (c.vertical ? " vertical" : " horizontal");
    }
    // The point moved about 25 mm to the left: so did the sagittal line in the coronal view, in mm of
    // its image (1.5 px: each line is drawn on the pixel holding it).
    const Line sagLine = renderedLine(coronal, Hue::Yellow, true);
    const double pxPerMm = coronal->imageRect().width() / coronal->geometry().width / coronal->geometry().pixel_mm;
    EXPECT_NEAR(p[0] - pBefore[0], 25, 1.51);
    EXPECT_NEAR(sagLine.at - sagLineBefore.at, (p[0] - pBefore[0]) * pxPerMm, 1.5);
    // A drag in the coronal view moves the axial plane (the red line in the sagittal view).
    const Vec3 low{p[0], coronal->geometry().centre_lps[1], -21};  // not halfway between two slices
    drag(coronal, coronal->widgetPoint(p), coronal->widgetPoint(low));
    EXPECT_EQ(axial->slice(), sliceIndexAt(volume(), SliceAxis::Axial, low));
    EXPECT_NEAR(renderedLine(sagittal, Hue::Red, false).at, sagittal->widgetPoint(w->crosshairPoint()).y(), 1.5);
    // A slice step in one view moves its line in the others.
    const double before = sagittal->widgetPoint(w->crosshairPoint()).y();
    key(axial, Qt::Key_PageUp);
    EXPECT_NEAR(w->crosshairPoint()[2], -21 + 2.5, 1.26);
    const double sagPxPerMm = sagittal->imageRect().height() / sagittal->geometry().height / sagittal->geometry().pixel_mm;
    EXPECT_NEAR(renderedLine(sagittal, Hue::Red, false).at, before - 2.5 * sagPxPerMm, 1.5);
}

TEST_F(LinkedMpr, CursorReadoutShowsPositionAndHu) {
    SliceView* axial = view(SliceAxis::Axial);
    struct Probe {
        Vec3 at;
        double hu;
    };
    // White matter (inside the ellipsoid centred (0, 2, 8), semi-axes 52, 70, 78, clear of the
    // ventricles) and the left lateral ventricle's centre (CSF).
    for (const Probe& probe : {Probe{{0, 40, 40}, kWhite}, Probe{{-11, 5, 15}, kCsf}}) {
        w->setCrosshairPoint(probe.at);
        const Vec3 on{probe.at[0], probe.at[1], axial->geometry().centre_lps[2]};
        mouse(axial, QEvent::MouseMove, axial->widgetPoint(on), Qt::NoButton, Qt::NoButton);
        const QString r = axial->readout();
        EXPECT_NEAR(number(r, "LPS \\((-?[0-9.]+),"), on[0], 0.06) << r.toStdString();
        EXPECT_NEAR(number(r, "LPS \\([^,]+, (-?[0-9.]+),"), on[1], 0.06) << r.toStdString();
        EXPECT_NEAR(number(r, "LPS \\([^,]+, [^,]+, (-?[0-9.]+)\\)"), on[2], 0.06) << r.toStdString();
        EXPECT_NEAR(number(r, "mm  (-?[0-9]+) HU"), probe.hu, 0.5) << r.toStdString();
    }
    // The readout is drawn in the view's corner; the slice position and spacing in the other.
    EXPECT_TRUE(axial->slicePositionText().contains("2.50 mm slice")) << axial->slicePositionText().toStdString();
    EXPECT_TRUE(view(SliceAxis::Sagittal)->slicePositionText().contains("1.50 mm slice"));
    // Off the image: no readout.
    mouse(axial, QEvent::MouseMove, QPointF(2, 2), Qt::NoButton, Qt::NoButton);
    EXPECT_TRUE(axial->readout().isEmpty());
}

TEST_F(LinkedMpr, DistanceAndEllipseRoiWithTheMouse) {
    SliceView *axial = view(SliceAxis::Axial), *coronal = view(SliceAxis::Coronal);
    // Distance on the coronal plane (1.5 mm pixels, 2.5 mm slices: anisotropic in the plane).
    triggerTool(*w, "toolDistance");
    const double y = coronal->geometry().centre_lps[1];
    const Vec3 a{-30, y, -20}, b{30, y, 20};
    const Vec3 crossBefore = w->crosshairPoint();
    drag(coronal, coronal->widgetPoint(a), coronal->widgetPoint(b));
    ASSERT_EQ(panelLines(*w).size(), 1) << panelLines(*w).join("\n").toStdString();
    EXPECT_NEAR(number(panelLines(*w)[0], "distance ([0-9.]+) mm"), std::hypot(60.0, 40.0), 0.051);
    EXPECT_EQ(w->crosshairPoint(), crossBefore) << "the distance tool does not move the crosshair";
    EXPECT_GT(countColour(coronal, Hue::Orange), 50) << "the distance is drawn";

    // Ellipse ROI: a circle of radius 10 mm on the axial plane through the left ventricle's centre.
    triggerTool(*w, "toolEllipse");
    w->setCrosshairPoint({-11, 5, 15});
    const double z = axial->geometry().centre_lps[2];
    const Vec3 c{-11, 5, z}, corner{-11 + 10, 5 + 10, z};  // radiological: image +x is L, +y is P
    drag(axial, axial->widgetPoint(c), axial->widgetPoint(corner));
    ASSERT_EQ(panelLines(*w).size(), 2);
    const QString roi = panelLines(*w)[0].contains("ROI") ? panelLines(*w)[0] : panelLines(*w)[1];
    // The ventricle's cross-section at this z: semi-axes 7 × 32 mm scaled by √(1 − ((z − 15)/12)²).
    const double k = std::sqrt(1 - std::pow((z - 15) / 12, 2));
    const double p = ellipseFractionOfDisc(10, 7 * k, 32 * k);
    const double mean = kWhite + p * (kCsf - kWhite), sd = (kWhite - kCsf) * std::sqrt(p * (1 - p));
    // Tolerances: partial-volume voxels at the ventricle's wall (1.5 mm pixels, interpolated again)
    // keep the mean within 0.5 HU and can only pull samples towards it: the SD lies between 80 % and
    // 100 % of the sharp-edged mixture's (the text has one decimal).
    EXPECT_NEAR(number(roi, "mean (-?[0-9.]+) HU"), mean, 0.5) << roi.toStdString();
    EXPECT_LE(number(roi, "SD ([0-9.]+)"), 1.01 * sd + 0.05) << roi.toStdString();
    EXPECT_GE(number(roi, "SD ([0-9.]+)"), 0.8 * sd) << roi.toStdString();
    EXPECT_NEAR(number(roi, "min (-?[0-9.]+)"), kCsf, 0.5) << roi.toStdString();
    EXPECT_NEAR(number(roi, "max (-?[0-9.]+)"), kWhite, 0.5) << roi.toStdString();
    EXPECT_NEAR(number(roi, "area ([0-9.]+) mm²"), std::numbers::pi * 100, 0.051) << roi.toStdString();
    EXPECT_TRUE(roi.startsWith("axial")) << roi.toStdString();
    EXPECT_GT(countColour(axial, Hue::Cyan), 50) << "the ROI and its values are drawn";
    // Off its slice the ROI is not drawn; back on it, it is.
    key(axial, Qt::Key_PageUp, Qt::ShiftModifier);
    EXPECT_LT(countColour(axial, Hue::Cyan), 5);
    key(axial, Qt::Key_PageDown, Qt::ShiftModifier);
    EXPECT_GT(countColour(axial, Hue::Cyan), 50);

    // Saved with the preview PNG: the values in its text, the slice views beside it.
    const fs::path dir = fs::path(viewer_test::tempDir().toStdString()) / "saved";
    fs::create_directories(dir);
    w->savePreviewPng(QString::fromStdString((dir / "preview.png").string()));
    const QImage saved(QString::fromStdString((dir / "preview.png").string()));
    ASSERT_FALSE(saved.isNull());
    EXPECT_TRUE(saved.text("Measurements").contains("distance")) << saved.text("Measurements").toStdString();
    EXPECT_TRUE(saved.text("Measurements").contains("ROI mean"));
    const QImage slices(QString::fromStdString((dir / "preview-slices.png").string()));
    EXPECT_FALSE(slices.isNull());

    // A new study clears them.
    w->markLoading("next");
    EXPECT_EQ(w->measurementsList()->count(), 0);
    w->openVolume(*series_);
    EXPECT_EQ(w->measurementsList()->count(), 0);
    for (const SliceAxis ax : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal})
        EXPECT_TRUE(view(ax)->measurements().empty());
}

TEST_F(LinkedMpr, ZoomPanAndSliceSteps) {
    SliceView* axial = view(SliceAxis::Axial);
    const QPointF at = axial->widgetPoint({20, -30, 0});
    const Vec3 under = axial->patientPoint(at);
    wheel(axial, at, 120, Qt::ControlModifier);
    wheel(axial, at, 120, Qt::ControlModifier);
    EXPECT_NEAR(axial->zoom(), 1.5625, 1e-9);
    const Vec3 still = axial->patientPoint(at);
    EXPECT_NEAR(still[0], under[0], 1e-6) << "zoom keeps the point under the cursor";
    EXPECT_NEAR(still[1], under[1], 1e-6);
    const QPointF panBefore = axial->pan();
    drag(axial, at, at + QPointF(30, -20), Qt::MiddleButton);
    EXPECT_NEAR(axial->pan().x() - panBefore.x(), 30, 1e-9);
    EXPECT_NEAR(axial->pan().y() - panBefore.y(), -20, 1e-9);
    drag(axial, at, at + QPointF(-10, 5), Qt::LeftButton, Qt::ShiftModifier);
    EXPECT_NEAR(axial->pan().x() - panBefore.x(), 20, 1e-9);
    // Zoom and pan are per view.
    EXPECT_EQ(view(SliceAxis::Coronal)->zoom(), 1);
    EXPECT_EQ(view(SliceAxis::Coronal)->pan(), QPointF());
    // Slice steps: the wheel and Page Up/Down one slice, Shift ten.
    const int s0 = axial->slice();
    wheel(axial, at, 120);
    EXPECT_EQ(axial->slice(), s0 + 1);
    wheel(axial, at, -120, Qt::ShiftModifier);
    EXPECT_EQ(axial->slice(), s0 + 1 - 10);
    key(axial, Qt::Key_PageUp, Qt::ShiftModifier);
    EXPECT_EQ(axial->slice(), s0 + 1);
    key(axial, Qt::Key_PageDown);
    EXPECT_EQ(axial->slice(), s0);
    // The crosshair followed the slice along the axial normal.
    EXPECT_NEAR(w->crosshairPoint()[2], axial->geometry().centre_lps[2], 1e-6);
}

TEST(LinkedMprGe, ScreenshotWithDistanceAndRoi) {
    const fs::path ge = fs::path(HDRVR_SHARED_DATA) / "ct_head_ge_tilt_varspacing";
    if (!fs::exists(ge)) GTEST_SKIP() << "shared data absent: " << ge;
    QSettings().clear();
    MainWindow w;
    w.resize(1600, 1000);
    w.setRenderSize(160);
    w.show();
    auto series = viewer_test::loadFirstVolume(ge);
    ASSERT_TRUE(series);
    w.openVolume(series);
    ASSERT_TRUE(waitForFullRender(w));
    SliceView* axial = w.sliceView(SliceAxis::Axial);
    const Vec3 c = volumeCentre(*series->volume);
    w.setCrosshairPoint({c[0] + 20, c[1] + 10, c[2] + 10});
    triggerTool(w, "toolDistance");
    const double z = axial->geometry().centre_lps[2];
    drag(axial, axial->widgetPoint({c[0] - 60, c[1] - 20, z}), axial->widgetPoint({c[0] + 60, c[1] - 20, z}));
    triggerTool(w, "toolEllipse");
    drag(axial, axial->widgetPoint({c[0] - 25, c[1] + 25, z}), axial->widgetPoint({c[0] - 12, c[1] + 37, z}));
    triggerTool(w, "toolNavigate");
    ASSERT_EQ(w.measurementsList()->count(), 2);
    EXPECT_TRUE(panelLines(w).join(" ").contains("HU"));
    mouse(axial, QEvent::MouseMove, axial->widgetPoint({c[0] + 5, c[1] + 5, z}), Qt::NoButton, Qt::NoButton);
    EXPECT_FALSE(axial->readout().isEmpty());
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_linked_mpr_ge.png")));
}

}  // namespace

