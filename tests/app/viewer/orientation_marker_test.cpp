// The viewer's orientation under Xvfb: phantom series written for the purpose (stacked both ways,
// flipped, coronal, sagittal, oblique, feet-first; a bead marks the patient's left) opened in the real
// main window. The slice views' letters and where the bead and the teeth land are read back from the
// widgets' pixels; the 3D view's first frame (anterior view) puts the patient's left on the right.
// The import-warnings banner, the stale views while a study loads, and stored units for raw data
// (window/level, cursor readout, ROI).
#include "qt_test_env.h"

#include "app/viewer/main_window.h"
#include "app/viewer/render_view.h"
#include "app/viewer/slice_view.h"
#include "app/viewer/volume_import.h"

#include "dicom/head_phantom.h"
#include "render/mpr.h"

#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMouseEvent>
#include <QSettings>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;
using viewer_test::waitForFullRender;
namespace fs = std::filesystem;

namespace {

const Vec3 kTooth{0, -63, -69};
const Vec3 kBead{40, 0, 30};

struct Case {
    const char* name;
    dicom::HeadPhantomSpec spec;
};

std::vector<Case> cases() {
    dicom::HeadPhantomSpec b;
    b.columns = b.rows = 100, b.slices = 40, b.pixel_mm = 2, b.slice_mm = 4, b.left_marker = true;
    b.patient_position = "HFS";
    std::vector<Case> out;
    auto add = [&](const char* n, auto&& edit) {
        dicom::HeadPhantomSpec s = b;
        edit(s);
        out.push_back({n, s});
    };
    add("axial_inferior_to_superior", [](auto&) {});
    add("axial_superior_to_inferior", [](auto& s) { s.reverse_stack = true; });
    add("rows_flipped", [](auto& s) { s.orientation = {-1, 0, 0, 0, 1, 0}; });
    add("columns_flipped", [](auto& s) { s.orientation = {1, 0, 0, 0, -1, 0}; });
    add("acquired_coronal", [](auto& s) { s.orientation = {1, 0, 0, 0, 0, -1}, s.rows = 80, s.slices = 50; });
    add("acquired_sagittal", [](auto& s) { s.orientation = {0, 1, 0, 0, 0, -1}, s.rows = 80, s.slices = 50; });
    add("oblique_20deg_two_axes", [](auto& s) {
        const double a = 20 * std::numbers::pi / 180, c = std::cos(a), sn = std::sin(a);
        s.orientation = {c, sn, 0, -sn * c, c * c, sn};
        s.columns = s.rows = 120, s.slices = 50;
    });
    add("feet_first", [](auto& s) {
        s.patient_position = "FFS";
        s.orientation = {-1, 0, 0, 0, 1, 0};
        s.reverse_stack = true;
    });
    return out;
}

// Centroid of the bright grey pixels (> 128) inside the drawn image, as fractions of the image rect;
// the coloured reference lines drawn over the image are not grey and are left out.
struct Spot {
    double x = 0, y = 0;
    int n = 0;
};
Spot brightSpot(SliceView* v) {
    QCoreApplication::processEvents();
    const QImage g = v->grab().toImage();
    const QRectF r = v->imageRect();
    Spot s;
    double sx = 0, sy = 0;
    for (int y = int(r.top()) + 1; y < int(r.bottom()) - 1; ++y)
        for (int x = int(r.left()) + 1; x < int(r.right()) - 1; ++x)
            if (const QRgb c = g.pixel(x, y); qRed(c) == qGreen(c) && qGreen(c) == qBlue(c) && qGray(c) > 128)
                sx += x + 0.5, sy += y + 0.5, ++s.n;
    if (s.n) s.x = (sx / s.n - r.left()) / r.width(), s.y = (sy / s.n - r.top()) / r.height();
    return s;
}

// Letter pixels (the labels' yellow) in each margin strip around the image rect: top, bottom, left, right.
std::array<int, 4> letterPixels(SliceView* v) {
    const QImage g = v->grab().toImage();
    const QRectF r = v->imageRect();
    std::array<int, 4> n{};
    for (int y = 0; y < g.height(); ++y)
        for (int x = 0; x < g.width(); ++x) {
            const QColor c = g.pixelColor(x, y);
            if (!(c.red() > 200 && c.green() > 170 && c.blue() < 120)) continue;
            const bool midX = x > r.left() + r.width() * 0.3 && x < r.right() - r.width() * 0.3;
            const bool midY = y > r.top() + r.height() * 0.3 && y < r.bottom() - r.height() * 0.3;
            if (y < r.top() && midX) ++n[0];
            if (y > r.bottom() && midX) ++n[1];
            if (x < r.left() && midY) ++n[2];
            if (x > r.right() && midY) ++n[3];
        }
    return n;
}

class OrientationGui : public ::testing::TestWithParam<Case> {
protected:
    void SetUp() override {
        QSettings().clear();
        w = std::make_unique<MainWindow>();
        w->resize(1400, 900);
        w->setRenderSize(96);
        w->show();
    }
    void TearDown() override {
        if (w) w->close();
        w.reset();
    }
    std::unique_ptr<MainWindow> w;
};

TEST_P(OrientationGui, SliceLabelsAndStructuresOnScreen) {
    const Case& c = GetParam();
    const fs::path dir = fs::path(viewer_test::tempDir().toStdString()) / c.name;
    dicom::writeHeadPhantom(dir, c.spec);
    auto series = viewer_test::loadFirstVolume(dir);
    ASSERT_TRUE(series);
    w->setOperator(Operator::MaxValue);
    w->openVolume(series);
    ASSERT_TRUE(waitForFullRender(*w)) << c.name;
    const Volume& v = *series->volume;
    // Bead: 40 mm left of the midline, 30 mm superior. Teeth: anterior, inferior, midline.
    for (const SliceAxis a : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal}) {
        SliceView* view = w->sliceView(a);
        for (const auto& [at, lo] : {std::pair{kBead, 2900.0}, std::pair{kTooth, 2000.0}}) {
            view->setSlice(sliceIndexAt(v, a, at));
            view->setWindowLevel({2, lo});  // only what is denser than `lo` is bright
            const auto want = view->geometry().imagePoint(at);
            const Spot s = brightSpot(view);
            ASSERT_GT(s.n, 3) << c.name << " " << toString(a);
            // Tolerance: 5 % of the image (the teeth's arch spans 20 % of the axial width, its centroid
            // is 8 mm behind its front).
            const double tol = at == kTooth && a == SliceAxis::Axial ? 0.08 : 0.05;
            EXPECT_NEAR(s.x, want[0] / view->geometry().width, tol) << c.name << " " << toString(a);
            if (!(at == kTooth && a == SliceAxis::Axial)) {
                EXPECT_NEAR(s.y, want[1] / view->geometry().height, tol) << c.name << " " << toString(a);
            }
            // And the side the viewer sees (radiological), in mm from the image centre.
            const SliceGeometry& g = view->geometry();
            const double dx = (s.x - 0.5) * g.width * g.pixel_mm, dy = (s.y - 0.5) * g.height * g.pixel_mm;
            if (at == kBead && a != SliceAxis::Sagittal) {
                EXPECT_GT(dx, 30) << c.name << " " << toString(a) << ": the patient's left on the viewer's right";
            }
            if (at == kTooth && a == SliceAxis::Axial) {
                EXPECT_LT(dy, -40) << c.name << ": anterior up";
            }
            if (at == kTooth && a != SliceAxis::Axial) {
                EXPECT_GT(dy, 50) << c.name << " " << toString(a) << ": inferior down";
            }
            if (at == kTooth && a == SliceAxis::Sagittal) {
                EXPECT_LT(dx, -40) << c.name << ": anterior on the left";
            }
        }
        const EdgeLabels l = view->labels();
        const std::string got = l.top + l.bottom + l.left + l.right;
        EXPECT_EQ(got, a == SliceAxis::Axial ? "APRL" : a == SliceAxis::Coronal ? "SIRL" : "SIAP") << c.name;
        const auto letters = letterPixels(view);
        for (int e = 0; e < 4; ++e) EXPECT_GT(letters[size_t(e)], 5) << c.name << " " << toString(a) << " edge " << e;
    }
    // The 3D view's first frame, azimuth 0 / elevation 0: the anterior view. Max-value: the bead
    // (3000 HU) is on the viewer's right and up.
    const auto out = w->lastOutput();
    ASSERT_TRUE(out);
    const Image& m = out->result.projected;
    int right = 0, left = 0, up = 0, down = 0;
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
            if (m.at(x, y) > 2900) (x < m.width / 2 ? left : right)++, (y < m.height / 2 ? up : down)++;
    EXPECT_GT(right, 3) << c.name;
    EXPECT_EQ(left, 0) << c.name;
    EXPECT_EQ(down, 0) << c.name;
    // The orientation marker is drawn over the 3D view.
    auto* marker = w->renderView()->findChild<QWidget*>("orientationMarker");
    ASSERT_TRUE(marker);
    EXPECT_TRUE(marker->isVisible());
    if (std::string(c.name) == "oblique_20deg_two_axes") {
        w->setOperator(Operator::Dvr);
        ASSERT_TRUE(waitForFullRender(*w));
        for (const SliceAxis a : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal}) {
            w->sliceView(a)->setWindowLevel({400, 40});
            w->sliceView(a)->setSlice(sliceIndexAt(v, a, kTooth));
        }
        QCoreApplication::processEvents();
        EXPECT_TRUE(w->grab().save(viewer_test::artifactPath("viewer_orientation_oblique.png")));
    }
}

INSTANTIATE_TEST_SUITE_P(Phantom, OrientationGui, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(ViewerImportSafety, AllWarningsStayVisibleAndViewsGoStaleWhileLoading) {
    const fs::path ge = fs::path(HDRVR_SHARED_DATA) / "ct_head_ge_tilt_varspacing";
    if (!fs::exists(ge)) GTEST_SKIP() << "shared data absent: " << ge;
    QSettings().clear();
    MainWindow w;
    w.resize(1400, 900);
    w.setRenderSize(96);
    w.show();
    auto series = viewer_test::loadFirstVolume(ge);
    ASSERT_TRUE(series);
    // The series browser's warnings (tilt, uneven spacing) travel with the loaded series.
    ASSERT_GE(series->warnings.size(), 2u);
    w.openVolume(series);
    ASSERT_TRUE(waitForFullRender(w));
    QLabel* banner = w.warningsBanner();
    ASSERT_TRUE(banner);
    EXPECT_TRUE(banner->isVisible());
    for (const auto& text : series->warnings)
        EXPECT_TRUE(banner->text().contains(QString::fromStdString(text).toHtmlEscaped())) << text;
    // Still there after renders and slice changes.
    w.setOperator(Operator::MaxValue);
    ASSERT_TRUE(waitForFullRender(w));
    w.sliceView(SliceAxis::Axial)->setSlice(3);
    EXPECT_TRUE(banner->isVisible());
    EXPECT_EQ(w.sliceView(SliceAxis::Axial)->valueUnit(), "HU");
    EXPECT_TRUE(w.sliceView(SliceAxis::Axial)->labels().top == "A");
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_orientation_ge.png")));
    // A new study starts loading: the views are marked stale at once.
    w.markLoading("next study");
    for (const SliceAxis a : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal}) {
        EXPECT_TRUE(w.sliceView(a)->stale());
        EXPECT_TRUE(w.sliceView(a)->image().isNull());
    }
    EXPECT_TRUE(w.renderView()->image().isNull());
}

TEST(ViewerUnits, RawDataIsNotLabelledHu) {
    QSettings().clear();
    MainWindow w;
    w.resize(1200, 800);
    w.setRenderSize(64);
    w.show();
    auto s = std::make_shared<LoadedSeries>();
    auto v = std::make_shared<Volume>();
    v->dims = {16, 16, 16};
    v->hu.resize(v->voxelCount());
    for (size_t i = 0; i < v->hu.size(); ++i) v->hu[i] = float(i % 3000);
    s->volume = v;
    s->label = "raw";
    w.openVolume(s);
    ASSERT_TRUE(waitForFullRender(w));
    auto boxes = w.findChildren<QDoubleSpinBox*>();
    int hu = 0;
    for (auto* b : boxes) hu += b->suffix().contains("HU");
    EXPECT_EQ(hu, 0) << "no HU suffix on the window/level boxes for raw data";
    EXPECT_EQ(w.sliceView(SliceAxis::Axial)->valueUnit(), "stored units");
    EXPECT_FALSE(w.warningsBanner()->isVisible());
    // The cursor readout and an ROI say "value" and stored units, never HU.
    SliceView* axial = w.sliceView(SliceAxis::Axial);
    const Vec3 c = volumeCentre(*v), on{c[0], c[1], axial->geometry().centre_lps[2]};
    const QPointF at = axial->widgetPoint(on);
    QMouseEvent move(QEvent::MouseMove, at, axial->mapToGlobal(at), Qt::NoButton, Qt::NoButton, Qt::NoModifier);
    QCoreApplication::sendEvent(axial, &move);
    EXPECT_TRUE(axial->readout().contains("  value ")) << axial->readout().toStdString();
    EXPECT_TRUE(axial->readout().endsWith(" stored units")) << axial->readout().toStdString();
    EXPECT_FALSE(axial->readout().contains("HU"));
    ASSERT_TRUE(axial->addEllipse(on, {on[0] + 3, on[1] + 3, on[2]}));
    EXPECT_TRUE(axial->measurements().front().text(axial->valueUnit()).contains(" stored units, SD"));
}

}  // namespace
