// The VTK GPU path hosted in a QOpenGLWidget (vtk_gl_view.h, render/vtk/embedded_view.h): VTK ray
// casts in the widget's own OpenGL context and the widget shows the viewer's tone-mapped image.
// Checked: the grabbed framebuffer agrees with the CPU reference's tone-mapped image of the same
// scene and camera; a drag rotates at level of detail and settles to full quality; the wheel zooms;
// pan moves the image without rendering again; reset restores the first image; in the main window
// the hosted view replaces RenderView for the vtk-gpu renderer. Screenshots go to build/artifacts/.
// Figures printed: "[hosted] ..." lines.
#include "qt_test_env.h"

#include "app/viewer/display_image.h"
#include "app/viewer/main_window.h"
#include "app/viewer/render_view.h"
#include "app/viewer/synthetic_head.h"
#include "app/viewer/vtk_gl_view.h"

#include "hdr/perception/jnd_error.h"
#include "hdr/io/profile_json.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "support/jnd_expect.h"

#include <QApplication>
#include <QMouseEvent>
#include <QSettings>
#include <QWheelEvent>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;

namespace {

constexpr int kSize = 256;

std::shared_ptr<const DisplayProfile> builtIn(const char* name) {
    return std::make_shared<const DisplayProfile>(loadDisplayProfile(
        std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays" / (std::string(name) + ".json")));
}

void mouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButton button, Qt::MouseButtons buttons,
           Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), button, buttons, mods);
    QApplication::sendEvent(w, &e);
}

// Per-pixel largest channel difference in 8-bit codes; returns {p99, max, mean}.
struct CodeDiff {
    double p99 = 0, max = 0, mean = 0;
};
CodeDiff codeDiff(const QImage& a0, const QImage& b0) {
    const QImage a = a0.convertToFormat(QImage::Format_RGB32), b = b0.convertToFormat(QImage::Format_RGB32);
    EXPECT_EQ(a.size(), b.size());
    std::vector<double> d;
    for (int y = 0; y < std::min(a.height(), b.height()); ++y)
        for (int x = 0; x < std::min(a.width(), b.width()); ++x) {
            const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
            d.push_back(std::max({std::abs(qRed(p) - qRed(q)), std::abs(qGreen(p) - qGreen(q)),
                                  std::abs(qBlue(p) - qBlue(q))}));
        }
    CodeDiff r;
    if (d.empty()) return r;
    for (double v : d) r.mean += v / double(d.size());
    std::sort(d.begin(), d.end());
    r.p99 = d[size_t(0.99 * double(d.size() - 1))];
    r.max = d.back();
    return r;
}

// Blocks of f × f pixels (aligned at 0, 0) that are not all one colour.
int mixedBlocks(const QImage& img0, int f) {
    const QImage img = img0.convertToFormat(QImage::Format_RGB32);
    int n = 0;
    for (int by = 0; by + f <= img.height(); by += f)
        for (int bx = 0; bx + f <= img.width(); bx += f) {
            bool mixed = false;
            for (int y = by; y < by + f && !mixed; ++y)
                for (int x = bx; x < bx + f && !mixed; ++x) mixed = img.pixel(x, y) != img.pixel(bx, by);
            n += mixed;
        }
    return n;
}

// Pixels brighter than grey level 8 (the volume; the background is black).
int litPixels(const QImage& img0) {
    const QImage img = img0.convertToFormat(QImage::Format_RGB32);
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) n += qGray(img.pixel(x, y)) > 8;
    return n;
}

class HostedViewTest : public ::testing::Test {
protected:
    void SetUp() override {
        fields = std::make_shared<const DerivedFields>(std::make_shared<Volume>(syntheticHead(64)));
        profile = builtIn("hdr-projector-2700");
        screen = builtIn("lcd-desktop-300");
        settings.step_voxels = 0.5;  // the viewer's full quality on the GPU path (the cubic march is the CPU renderer's)
        view = std::make_unique<VtkGlView>();
        view->resize(kSize, kSize);
        view->setDisplay(screen, ToneMap::LogLinear, 0.0);
        setOperator(Operator::Dvr);
        view->show();
        ASSERT_TRUE(waitFor([&] { return view->embedded().framesRendered() > 0; }, 60000))
            << "the hosted view painted no frame; " << view->lastError().toStdString();
        ASSERT_TRUE(view->lastError().isEmpty()) << view->lastError().toStdString();
    }
    void TearDown() override { view.reset(); }
    void setOperator(Operator op) {
        tables = bind(linearRamp(*fields, operandOf(op), *profile), *profile, op, *fields, BindOptions{});
        view->setScene(fields, tables, settings);
    }
    // A full-quality frame of the current state (grabFramebuffer paints once more).
    QImage frame() {
        const int before = view->embedded().framesPainted();
        QImage img = view->grabFramebuffer();
        EXPECT_GT(view->embedded().framesPainted(), before);
        return img;
    }
    bool waitForFrame(bool levelOfDetail) {
        return waitFor([&] {
            return view->embedded().framesPainted() > 0 && view->embedded().lastWasInteractive() == levelOfDetail &&
                   !view->embedded().lastResult().luminance.empty();
        }, 30000);
    }
    std::shared_ptr<const DerivedFields> fields;
    std::shared_ptr<const DisplayProfile> profile, screen;
    RenderTables tables;
    RenderSettings settings;
    std::unique_ptr<VtkGlView> view;
};

TEST_F(HostedViewTest, ShowsTheCpuReferencesToneMappedImage) {
    struct Case {
        Operator op;
        ToneMap toneMap;
        double exposure;
        double azimuth, elevation;
    };
    // MIP from a turned camera: looking exactly along a volume axis (azimuth 0, elevation 0) the GPU
    // path's maxima differ from the CPU's by up to ~190 HU on ~2% of the pixels (p99 66 JND) with
    // split_at_cells on (0.001 JND with it off; empty-space skipping makes no difference) — the
    // offscreen VtkGpuRenderer gives the same floats as the hosted view there, so it is the GPU
    // integral's, not the hosting's (reported; vtk_renderer_test's cameras are all turned).
    for (const Case c : {Case{Operator::Dvr, ToneMap::LogLinear, 0.0, 0, 0}, Case{Operator::Dvr, ToneMap::LogLinear, 2.0, 0, 0},
                         Case{Operator::MaxValue, ToneMap::JndRange, 0.0, 30, 15},
                         Case{Operator::SumValue, ToneMap::LogLinear, -1.0, -20, 10}}) {
        SCOPED_TRACE(std::string(toString(c.op)) + " " + toString(c.toneMap) + " " + std::to_string(c.exposure));
        setOperator(c.op);
        Camera turned = view->camera();
        turned.azimuth_deg = c.azimuth;
        turned.elevation_deg = c.elevation;
        view->setCamera(turned);
        view->setDisplay(screen, c.toneMap, c.exposure);
        const QImage hosted = frame();
        ASSERT_TRUE(view->lastError().isEmpty()) << view->lastError().toStdString();
        ASSERT_EQ(hosted.size(), QSize(kSize, kSize));
        const RenderResult& gpu = view->embedded().lastResult();
        ASSERT_EQ(gpu.luminance.width, kSize);
        EXPECT_FALSE(view->embedded().lastWasInteractive());
        EXPECT_GT(litPixels(hosted), kSize * kSize / 10) << "the head should cover a tenth of the view";

        Camera cam = view->camera();
        ASSERT_EQ(cam.width, kSize);
        const RenderResult cpu = CpuRaycaster().render(*fields, tables, cam, settings);
        const QImage reference = previewImage(cpu.luminance, cpu.a_star, cpu.b_star, *screen, c.toneMap, c.exposure);
        // The widget shows exactly the display image of the GPU path's float luminance ...
        const QImage own = previewImage(gpu.luminance, gpu.a_star, gpu.b_star, *screen, c.toneMap, c.exposure);
        const CodeDiff self = codeDiff(hosted, own);
        EXPECT_EQ(self.max, 0) << "grabbed framebuffer vs previewImage of the hosted view's own float result";
        // ... which agrees with the CPU reference's: p99 ≤ 1 code, max ≤ 12 codes (8-bit, largest
        // channel; a handful of pixels at silhouettes differ by float rounding, see vtk_renderer.h).
        const CodeDiff d = codeDiff(hosted, reference);
        const JndErrorStats dj = compareInJnd(gpu.luminance, cpu.luminance);
        std::printf("[hosted] %s %s %+.1f stops, az %.0f el %.0f: vs CPU p99 %.0f max %.0f mean %.3f codes; luminance p99 %.3f JND; "
                    "frame %.1f ms\n",
                    toString(c.op), toString(c.toneMap), c.exposure, c.azimuth, c.elevation, d.p99, d.max, d.mean,
                    dj.p99, view->embedded().lastRenderSeconds() * 1e3);
        EXPECT_LE(d.p99, 1.0);
        EXPECT_LE(d.max, 12.0);
        EXPECT_PRED_FORMAT2(hdrvr::test::jndP99AtMost, dj, 0.1) << "p99 |ΔJND| of the luminance vs the CPU";
    }
}

TEST_F(HostedViewTest, DragRotatesAtLevelOfDetailThenSettlesToFullQuality) {
    const QImage before = frame();
    const QPointF p(kSize / 2.0, kSize / 2.0);
    mouse(view.get(), QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
    mouse(view.get(), QEvent::MouseMove, p + QPointF(40, 30), Qt::NoButton, Qt::LeftButton);
    EXPECT_DOUBLE_EQ(view->camera().azimuth_deg, -20.0) << "half a degree per pixel, dragging right";
    EXPECT_DOUBLE_EQ(view->camera().elevation_deg, 15.0) << "half a degree per pixel, dragging down";
    EXPECT_TRUE(view->interacting());
    ASSERT_TRUE(waitForFrame(true)) << "no level-of-detail frame while dragging";
    const double lodMs = view->embedded().lastRenderSeconds() * 1e3;
    const RenderResult& lod = view->embedded().lastResult();
    EXPECT_EQ(lod.luminance.width, kSize / VtkGlView::lodFactor);
    const QImage dragging = view->grabFramebuffer();
    EXPECT_EQ(dragging.size(), QSize(kSize, kSize)) << "the LOD image is drawn enlarged to the view";
    EXPECT_EQ(mixedBlocks(dragging, VtkGlView::lodFactor), 0) << "the LOD image is drawn as 4×4 blocks";
    mouse(view.get(), QEvent::MouseButtonRelease, p + QPointF(40, 30), Qt::LeftButton, Qt::NoButton);
    EXPECT_FALSE(view->interacting());
    ASSERT_TRUE(waitForFrame(false)) << "no full-quality frame after the release";
    const QImage after = frame();
    const double fullMs = view->embedded().lastRenderSeconds() * 1e3;
    EXPECT_EQ(view->embedded().lastResult().luminance.width, kSize);
    const CodeDiff turned = codeDiff(before, after), lodVsFull = codeDiff(dragging, after);
    std::printf("[hosted] rotate az -20 el +15 deg: mean |delta| %.3f codes; LOD vs full at the same camera: mean %.3f "
                "codes; frame %.1f ms at LOD (%d px), %.1f ms full (%d px)\n", turned.mean, lodVsFull.mean, lodMs,
                kSize / VtkGlView::lodFactor, fullMs, kSize);
    EXPECT_GT(turned.mean, 1.0) << "turning the head changes the image";
    EXPECT_GT(mixedBlocks(after, VtkGlView::lodFactor), 100) << "the full-quality image has detail within 4×4 blocks";
    EXPECT_LT(lodVsFull.mean, 8.0) << "the LOD frame shows the same view, coarser";
    view->grabFramebuffer().save(viewer_test::artifactPath("hosted_view_rotated.png"));
}

TEST_F(HostedViewTest, WheelZoomsPanMovesResetRestores) {
    const QImage first = frame();
    const int lit0 = litPixels(first);
    QWheelEvent wheel(QPointF(100, 100), view->mapToGlobal(QPointF(100, 100)), QPoint(), QPoint(0, 240), Qt::NoButton,
                      Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(view.get(), &wheel);
    EXPECT_NEAR(view->camera().zoom, 1.21, 1e-12) << "1.1 per notch, two notches";
    ASSERT_TRUE(waitForFrame(true));
    ASSERT_TRUE(waitForFrame(false)) << "no full-quality frame after the wheel settled";
    const QImage zoomed = frame();
    EXPECT_GT(litPixels(zoomed), lit0 * 1.15) << "zooming in by 1.21 enlarges the head (area ~1.46×)";

    // Shift+left drag pans: the same image moved by whole pixels, no new ray cast.
    const int rendered = view->embedded().framesRendered();
    mouse(view.get(), QEvent::MouseButtonPress, QPointF(50, 50), Qt::LeftButton, Qt::LeftButton, Qt::ShiftModifier);
    mouse(view.get(), QEvent::MouseMove, QPointF(70, 60), Qt::NoButton, Qt::LeftButton, Qt::ShiftModifier);
    mouse(view.get(), QEvent::MouseButtonRelease, QPointF(70, 60), Qt::LeftButton, Qt::NoButton, Qt::ShiftModifier);
    EXPECT_EQ(view->pan(), QPointF(20, 10));
    const QImage panned = frame();
    EXPECT_EQ(view->embedded().framesRendered(), rendered) << "panning only moves the drawn image";
    EXPECT_EQ(codeDiff(panned.copy(20, 10, kSize - 20, kSize - 10), zoomed.copy(0, 0, kSize - 20, kSize - 10)).max, 0);

    // R resets: the first image again (the same camera renders the same floats).
    QKeyEvent r(QEvent::KeyPress, Qt::Key_R, Qt::NoModifier, "r");
    QApplication::sendEvent(view.get(), &r);
    EXPECT_EQ(view->camera().zoom, 1.0);
    EXPECT_EQ(view->pan(), QPointF(0, 0));
    EXPECT_EQ(codeDiff(frame(), first).max, 0) << "reset restores the first image";
}

TEST(HostedViewInMainWindow, ReplacesTheRenderViewForTheGpuRenderer) {
    QSettings().clear();
    auto w = std::make_unique<MainWindow>();
    w->resize(1200, 800);
    w->setRenderSize(128);
    w->show();
    auto series = std::make_shared<LoadedSeries>();
    series->volume = std::make_shared<Volume>(syntheticHead(48));
    series->label = "synthetic head";
    w->openVolume(series);
    ASSERT_TRUE(viewer_test::waitForFullRender(*w));
    EXPECT_FALSE(w->hostedViewActive());
    w->setRenderer("vtk-gpu");
    ASSERT_TRUE(w->hostedViewActive());
    VtkGlView* v = w->hostedView();
    ASSERT_TRUE(waitFor([&] { return w->lastOutput()->renderer == "vtk-gpu" || !w->lastError().isEmpty(); }, 120000));
    ASSERT_TRUE(viewer_test::waitForFullRender(*w, 120000));
    ASSERT_TRUE(waitFor([&] { return v->embedded().framesRendered() > 0 && !v->embedded().lastResult().luminance.empty(); }));
    EXPECT_TRUE(v->lastError().isEmpty()) << v->lastError().toStdString();
    EXPECT_GT(litPixels(v->grabFramebuffer()), 1000);
    // The orientation marker is drawn over the GL image, as over the CPU view.
    auto* marker = v->findChild<QWidget*>("orientationMarker");
    ASSERT_TRUE(marker);
    EXPECT_TRUE(marker->isVisible());
    EXPECT_GT(litPixels(marker->grab().toImage()), 20);
    // Exposure reaches the hosted view (re-mapped, not re-rendered): +2 stops brightens it.
    const double grey0 = meanGrey(v->grabFramebuffer());
    w->setExposure(2.0);
    QCoreApplication::processEvents();
    const double grey2 = meanGrey(v->grabFramebuffer());
    EXPECT_GT(grey2, grey0 + 2) << "mean grey at 0 and +2 stops";
    // A drag in the hosted view rotates it, and the float result follows at full quality.
    const QPointF c(v->width() / 2.0, v->height() / 2.0);
    mouse(v, QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
    mouse(v, QEvent::MouseMove, c + QPointF(-30, 10), Qt::NoButton, Qt::LeftButton);
    mouse(v, QEvent::MouseButtonRelease, c + QPointF(-30, 10), Qt::LeftButton, Qt::NoButton);
    EXPECT_DOUBLE_EQ(v->camera().azimuth_deg, 15.0);
    // The float result follows once the hosted view has painted the settled camera (at level of detail).
    EXPECT_TRUE(waitFor([&] { return w->lastOutput()->camera.azimuth_deg == 15.0; }, 120000))
        << "the saved/presented result has the hosted camera";
    ASSERT_TRUE(viewer_test::waitForFullRender(*w, 120000));
    EXPECT_DOUBLE_EQ(w->lastOutput()->camera.azimuth_deg, 15.0);
    // The widget itself ray casts only level-of-detail frames (the GUI thread never waits for a full
    // frame); the full-quality frame it shows is the render worker's result, pixel for pixel.
    EXPECT_TRUE(v->embedded().defersFullQuality());
    ASSERT_TRUE(waitFor([&] { return !v->embedded().lastWasInteractive(); }, 20000)) << "the worker's frame is shown";
    EXPECT_EQ(v->embedded().lastResult().luminance.data, w->lastOutput()->result.luminance.data);
    QCoreApplication::processEvents();
    EXPECT_TRUE(w->grab().save(viewer_test::artifactPath("viewer_main_hosted_vtk.png")));
    // Back to the CPU reference: RenderView again, with the hosted view's camera.
    w->setRenderer("cpu-raycaster");
    EXPECT_FALSE(w->hostedViewActive());
    EXPECT_DOUBLE_EQ(w->renderView()->camera().azimuth_deg, 15.0);
    ASSERT_TRUE(viewer_test::waitForFullRender(*w));
    w->close();
}

}  // namespace
