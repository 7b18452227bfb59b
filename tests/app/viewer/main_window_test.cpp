// Drives the real main window: load a volume, switch operators, drag a TF control point and measure
// the change in JND, auto TFs and focus+context, exposure, the output window, the savers, settings
// and privacy. Screenshots of the window go to build/artifacts/.
#include "qt_test_env.h"

#include "app/resources.h"
#include "app/viewer/display_image.h"
#include "app/viewer/main_window.h"
#include "app/viewer/output_window.h"
#include "app/viewer/render_view.h"
#include "app/viewer/synthetic_head.h"
#include "app/viewer/tf_editor.h"

#include "hdr/perception/gsdf.h"
#include "hdr/io/image_io.h"
#include "hdr/perception/jnd_error.h"
#include "hdr/display/present.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/head_phantom_volume.h"
#include "render/io/preset_json.h"
#include "support/jnd_expect.h"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QFile>
#include <QLabel>
#include <QMouseEvent>
#include <QPushButton>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QTextBrowser>
#include <QTextDocument>
#include <QTimer>
#include <QTest>
#include <QWheelEvent>
#include <QUrl>
#include <QSettings>
#include <QStatusBar>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;
using viewer_test::waitForFullRender;

namespace {

std::shared_ptr<const LoadedSeries> smallHead(int n = 48) {
    auto s = std::make_shared<LoadedSeries>();
    s->volume = std::make_shared<Volume>(syntheticHead(n));
    s->label = "synthetic head";
    s->patientName = "DOE^JANE";
    s->patientId = "PID-4711";
    return s;
}

void mouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButton button, Qt::MouseButtons buttons) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), button, buttons, Qt::NoModifier);
    QApplication::sendEvent(w, &e);
}

// Drags point `index` of the editor's current channel by (dx, dy) pixels with real mouse events.
void dragPoint(TfEditor* ed, int index, QPointF delta) {
    const QPointF p = ed->pointPosition(index);
    mouse(ed, QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
    mouse(ed, QEvent::MouseMove, p + delta * 0.5, Qt::NoButton, Qt::LeftButton);
    mouse(ed, QEvent::MouseMove, p + delta, Qt::NoButton, Qt::LeftButton);
    mouse(ed, QEvent::MouseButtonRelease, p + delta, Qt::LeftButton, Qt::NoButton);
}

std::vector<double> jndImage(const Image& L) {
    std::vector<double> j(L.pixels());
    for (size_t i = 0; i < j.size(); ++i) j[i] = jndTable().index(L.data[i]);
    return j;
}

class MainWindowTest : public ::testing::Test {
protected:
    void SetUp() override {
        QSettings().clear();
        w = std::make_unique<MainWindow>();
        w->resize(1400, 900);
        w->setRenderSize(128);
        w->show();
        w->openVolume(smallHead());
        ASSERT_TRUE(waitForFullRender(*w)) << "no full render of the synthetic head within 60 s";
    }
    void TearDown() override {
        if (w) w->close();
        w.reset();
    }
    void screenshot(const QString& name) {
        QCoreApplication::processEvents();
        EXPECT_TRUE(w->grab().save(viewer_test::artifactPath(name))) << name.toStdString();
    }
    std::unique_ptr<MainWindow> w;
};

TEST_F(MainWindowTest, OpensAVolumeAndShowsItInAllViews) {
    auto out = w->lastOutput();
    ASSERT_TRUE(out);
    EXPECT_EQ(out->result.luminance.width, 128);
    EXPECT_EQ(out->op, Operator::Dvr);
    const auto [lo, hi] = std::pair(out->tables.black_cd_m2, out->tables.peak_cd_m2);
    double brightest = 0;
    for (float v : out->result.luminance.data) brightest = std::max(brightest, double(v));
    EXPECT_GT(brightest, lo * 10) << "the head should be visible above the display's black";
    EXPECT_LE(brightest, hi * (1 + 1e-6));
    EXPECT_FALSE(w->displayedImage().isNull());
    EXPECT_EQ(w->renderView()->image().width(), 128);
    for (auto a : {SliceAxis::Axial, SliceAxis::Coronal, SliceAxis::Sagittal})
        EXPECT_FALSE(w->sliceView(a)->image().isNull()) << toString(a);
    // The display's JND budget is on screen.
    EXPECT_TRUE(w->budgetText().contains(QString::number(w->profile().jndSteps()) + " JND"));
    screenshot("viewer_main_dvr.png");
}

TEST_F(MainWindowTest, ThePresetsMenuListsTheBuiltInPresetsAndLoadsOneInOneClick) {
    auto* menu = w->findChild<QMenu*>("presetsMenu");
    ASSERT_TRUE(menu);
    QMetaObject::invokeMethod(menu, "aboutToShow");  // the menu lists the presets as it opens
    QAction* mip = nullptr;
    int presets = 0;
    for (QAction* a : menu->actions()) {
        if (a->isSeparator() || !a->isEnabled()) continue;
        ++presets;
        if (a->text().startsWith("ct-bone-max ")) mip = a;
    }
    EXPECT_GE(presets, 6) << "the built-in presets of resources/presets";
    ASSERT_TRUE(mip) << "ct-bone-max is not in the Presets menu";
    EXPECT_FALSE(mip->toolTip().isEmpty()) << "its description";
    mip->trigger();
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->currentOperator(), Operator::MaxValue) << "the preset brings its operator";
    EXPECT_EQ(w->lastOutput()->op, Operator::MaxValue);
}

// The Help menu's action called `text` (without its '&').
QAction* helpAction(MainWindow& w, const QString& text) {
    for (QAction* top : w.menuBar()->actions())
        if (top->menu() && top->text().remove('&') == "Help")
            for (QAction* a : top->menu()->actions())
                if (a->text().remove('&') == text) return a;
    return nullptr;
}

TEST_F(MainWindowTest, HelpManualShowsTheReadmeWithItsImages) {
    QAction* manual = helpAction(*w, "Manual");
    ASSERT_TRUE(manual) << "Help → Manual";
    manual->trigger();
    auto* browser = w->findChild<QTextBrowser*>("manualBrowser");
    ASSERT_TRUE(browser);
    EXPECT_TRUE(browser->isVisible());
    const QString text = browser->toPlainText();
    EXPECT_TRUE(text.contains("What the main job does")) << "the README's sections";
    EXPECT_TRUE(text.contains("Architecture"));
    EXPECT_FALSE(text.contains("](docs/")) << "Markdown images rendered as images, not left as text";
    // The README's screenshots resolve against its folder: the document holds their pixels.
    const QVariant image = browser->document()->resource(QTextDocument::ImageResource, QUrl("docs/viewer_orientation.png"));
    EXPECT_TRUE(image.isValid() && !image.value<QImage>().isNull()) << "docs/viewer_orientation.png not loaded";
    browser->scrollToAnchor("Orientation");
    QCoreApplication::processEvents();
    EXPECT_TRUE(browser->window()->grab().save(viewer_test::artifactPath("viewer_manual.png")));
}

TEST_F(MainWindowTest, HelpKeyboardShortcutsListsTheMenusShortcuts) {
    QAction* keys = helpAction(*w, "Keyboard shortcuts");
    ASSERT_TRUE(keys);
    EXPECT_EQ(keys->shortcut(), QKeySequence(Qt::Key_F1));
    QString shown;
    // The box is modal: read it and close it from the event loop it runs.
    QTimer::singleShot(0, w.get(), [&] {
        if (auto* box = w->findChild<QMessageBox*>("shortcutsBox")) {
            shown = box->text();
            box->accept();
        }
    });
    keys->trigger();
    EXPECT_TRUE(shown.contains("F1")) << shown.toStdString();
    EXPECT_TRUE(shown.contains(QKeySequence(Qt::CTRL | Qt::Key_K).toString(QKeySequence::NativeText)))
        << "Tools › Calibrate display's shortcut";
    EXPECT_TRUE(shown.contains("Calibrate display"));
}

TEST_F(MainWindowTest, ACtStudyInHuOpensWithTheClinicalPreset) {
    // HU data (the head phantom) opens with the clinical CT preset: its operator, TF (fractions of
    // this display's JND budget), reference length and shading; data in stored units of no known
    // modality with the built-in default TF instead.
    auto series = std::make_shared<LoadedSeries>();
    series->volume = std::make_shared<Volume>(headPhantomVolume({64, 64, 48}, {3.6, 3.6, 4.0}));
    series->label = "head phantom";
    w->openVolume(series);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->presetName(), QString(app::kClinicalCtPreset));
    const Preset preset = loadPreset(std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "presets" /
                                     (std::string(app::kClinicalCtPreset) + ".json"));
    EXPECT_EQ(w->currentOperator(), preset.op);
    const TransferFunction want = preset.forDisplay(w->profile());
    ASSERT_EQ(w->userTf().level.points.size(), want.level.points.size());
    for (size_t i = 0; i < want.level.points.size(); ++i) {
        EXPECT_EQ(w->userTf().level.points[i].x, want.level.points[i].x) << i;
        EXPECT_NEAR(w->userTf().level.points[i].y, want.level.points[i].y, 1e-9) << i;
    }
    ASSERT_TRUE(preset.shading_limit_fraction.has_value()) << "the clinical preset shades its surfaces";
    const RenderSettings rs = w->renderSettings(false);
    EXPECT_TRUE(rs.shading.enabled);
    EXPECT_NEAR(rs.shading.limit_jnd, preset.shadingLimitJnd(w->profile()), 1e-9);
    EXPECT_EQ(w->lastOutput()->tables.reference_mm, preset.reference_mm);
    screenshot("viewer_main_clinical_ct.png");
    // Editing the TF leaves the preset; the next study in stored units gets the default TF.
    w->applyLinearRamp();
    EXPECT_TRUE(w->presetName().isEmpty());
    auto stored = std::make_shared<LoadedSeries>(*smallHead());
    auto v = std::make_shared<Volume>(*stored->volume);
    v->values_hu = false;
    v->modality.clear();
    stored->volume = v;
    w->openVolume(stored);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_TRUE(w->presetName().isEmpty());
    EXPECT_EQ(w->lastOutput()->tables.reference_mm, 10.0) << "DVR's default reference length";
    EXPECT_FALSE(w->renderSettings(false).shading.enabled);
}

TEST_F(MainWindowTest, TheCaptionOfThe3DViewHasADarkBackingOnABrightImage) {
    // A white image under the caption: the caption's box corner (inside its backing, outside the
    // glyphs) is dark, the image beside it stays white.
    RenderView* v = w->renderView();
    QImage white(v->size(), QImage::Format_RGB32);
    white.fill(Qt::white);
    v->setImage(white, "DVR · hdr-projector-2700");
    const QImage shot = v->grab().toImage();
    EXPECT_LT(qGray(shot.pixel(5, 4)), 100) << "the backing box";
    EXPECT_GT(qGray(shot.pixel(v->width() / 2, v->height() / 2)), 240) << "the image";
}

TEST_F(MainWindowTest, TheThickSlabMipPresetSetsASlabOnTheCrosshair) {
    auto* menu = w->findChild<QMenu*>("presetsMenu");
    ASSERT_TRUE(menu);
    QMetaObject::invokeMethod(menu, "aboutToShow");
    QAction* slabMip = nullptr;
    for (QAction* a : menu->actions())
        if (a->text().startsWith("ct-thick-slab-mip ")) slabMip = a;
    ASSERT_TRUE(slabMip) << "ct-thick-slab-mip is not in the Presets menu";
    slabMip->trigger();
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->currentOperator(), Operator::MaxValue);
    auto* thickness = w->findChild<QDoubleSpinBox*>("slabThickness");
    ASSERT_TRUE(thickness);
    EXPECT_EQ(thickness->value(), 20.0) << "the Cuts dock shows the preset's slab";
    const Cuts& cuts = w->lastOutput()->cuts;
    ASSERT_TRUE(cuts.slab.has_value());
    EXPECT_EQ(cuts.slab->thickness_mm, 20.0);
    EXPECT_EQ(cuts.slab->centre, w->crosshairPoint()) << "centred on the crosshair";
}

TEST_F(MainWindowTest, EveryOperatorRenders) {
    // Every row of the operator table, the first (DVR, where the window starts) last: each is a change.
    for (size_t k = 1; k <= kOperators.size(); ++k) {
        const Operator op = kOperators[k % kOperators.size()].op;
        w->setOperator(op);
        ASSERT_TRUE(waitForFullRender(*w)) << toString(op);
        auto out = w->lastOutput();
        EXPECT_EQ(out->op, op);
        EXPECT_EQ(w->tfEditor()->transferFunction().operand, operandOf(op)) << toString(op);
        // Something of the head is visible: the brightest pixel is at least 50 JND above black.
        double jmax = 0;
        for (float v : out->result.luminance.data) jmax = std::max(jmax, jndTable().index(v));
        EXPECT_GT(jmax - out->tables.jnd_min, 50.0) << toString(op);
        if (op == Operator::MaxValue) screenshot("viewer_main_mip.png");
        if (op == Operator::SumGradient) screenshot("viewer_main_sum_gradient.png");
    }
}

TEST_F(MainWindowTest, RaisingAControlPointBrightensWhereTheTfWentUp) {
    // Max of value: pixel = L(level(projected max)), so raising the TF's middle point raises exactly the
    // pixels whose projected maximum lies between the neighbouring points.
    w->setOperator(Operator::MaxValue);
    ASSERT_TRUE(waitForFullRender(*w));
    const auto before = w->lastOutput();
    TfEditor* ed = w->tfEditor();
    ASSERT_EQ(ed->pointCount(), 3);
    const auto pts = ed->transferFunction().level.points;
    const double yBefore = pts[1].y;

    dragPoint(ed, 1, QPointF(0, -40));
    // The drag itself gives a preview first (level of detail), then the full render.
    ASSERT_TRUE(waitForFullRender(*w));
    const auto after = w->lastOutput();
    const double yAfter = ed->transferFunction().level.points[1].y;
    ASSERT_GT(yAfter, yBefore + 20) << "the drag should have raised the point by ~40 px worth of JND";
    EXPECT_DOUBLE_EQ(ed->transferFunction().level.points[1].x, pts[1].x) << "a vertical drag keeps x";

    const auto jb = jndImage(before->result.luminance), ja = jndImage(after->result.luminance);
    ASSERT_EQ(jb.size(), ja.size());
    size_t inside = 0, outside = 0;
    double minGainInside = 1e9, maxChangeOutside = 0;
    for (size_t i = 0; i < jb.size(); ++i) {
        if (!before->result.hit[i]) continue;
        const double x = before->result.projected.data[i];
        // Expected gain: (yAfter − yBefore) · hat(x), the hat function of the middle point.
        const double hat = x <= pts[1].x ? (x - pts[0].x) / (pts[1].x - pts[0].x) : (pts[2].x - x) / (pts[2].x - pts[1].x);
        if (hat > 0.2 && hat < 1.0) {
            ++inside;
            minGainInside = std::min(minGainInside, ja[i] - jb[i]);
            const double expected = (yAfter - yBefore) * hat;
            EXPECT_NEAR(ja[i] - jb[i], expected, 0.25 + 0.01 * expected) << "pixel " << i << " projected " << x;
        } else if (hat <= 0) {
            ++outside;
            maxChangeOutside = std::max(maxChangeOutside, std::abs(ja[i] - jb[i]));
        }
    }
    EXPECT_GT(inside, 100u) << "pixels whose maximum is under the raised segment";
    EXPECT_GT(minGainInside, 0.2 * (yAfter - yBefore) - 0.25);
    EXPECT_LT(maxChangeOutside, 0.25) << "pixels outside the edited segment stay within 0.25 JND";
    EXPECT_TRUE(after->reusedMaxima) << "a TF edit of a max operator re-applies the TF to the projected maxima";
    screenshot("viewer_main_tf_raised.png");
}

TEST_F(MainWindowTest, SumsFillTheJndBudgetByDefault) {
    // The brightest pixel of a sum at the TF's top level (within 0.5 JND), as render --sum-normalize-max;
    // with the reference length's normalization instead the phantom's sum stays far below it.
    w->setOperator(Operator::SumGradient);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_TRUE(w->sumFillsBudget());
    auto brightest = [&] {
        const auto out = w->lastOutput();
        double L = 0;
        for (float v : out->result.luminance.data) L = std::max(L, double(v));
        return out->tables.levelOf(L);
    };
    const double top = w->userTf().level.points.back().y;
    EXPECT_NEAR(brightest(), top, 0.5);
    EXPECT_EQ(w->lastOutput()->tables.sum_normalization, SumNormalization::ImageMax);
    w->setSumFillsBudget(false);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->lastOutput()->tables.sum_normalization, SumNormalization::ReferenceLength);
    EXPECT_LT(brightest(), 0.5 * top);
}

TEST_F(MainWindowTest, RaisingAControlPointNeverDarkensASum) {
    // Monotone only under the reference length's normalization (raising the TF where the brightest
    // pixel is would dim the others under the image-max one).
    w->setSumFillsBudget(false);
    w->setOperator(Operator::SumValue);
    ASSERT_TRUE(waitForFullRender(*w));
    const auto before = w->lastOutput();
    dragPoint(w->tfEditor(), 1, QPointF(0, -50));
    ASSERT_TRUE(waitForFullRender(*w));
    const auto after = w->lastOutput();
    const auto jb = jndImage(before->result.luminance), ja = jndImage(after->result.luminance);
    double gain = 0, worst = 0;
    for (size_t i = 0; i < jb.size(); ++i) {
        gain += ja[i] - jb[i];
        worst = std::min(worst, ja[i] - jb[i]);
    }
    EXPECT_GT(gain / double(jb.size()), 1.0) << "mean gain in JND";
    EXPECT_GT(worst, -0.25) << "a sum is monotone in the TF: no pixel darker by more than 0.25 JND";
}

TEST_F(MainWindowTest, DraggingGivesAPreviewThenFullQuality) {
    TfEditor* ed = w->tfEditor();
    const QPointF p = ed->pointPosition(1);
    int previews = 0, fulls = 0;
    auto c = QObject::connect(w.get(), &MainWindow::imageUpdated, [&](bool preview) { (preview ? previews : fulls)++; });
    mouse(ed, QEvent::MouseButtonPress, p, Qt::LeftButton, Qt::LeftButton);
    mouse(ed, QEvent::MouseMove, p + QPointF(0, -30), Qt::NoButton, Qt::LeftButton);
    ASSERT_TRUE(waitFor([&] { return previews > 0; }));
    // A third of the full size at most; smaller where the last preview took longer than its budget
    // (previewSize: a loaded machine), never under 32.
    EXPECT_LE(w->lastOutput()->result.luminance.width, 128 / 3);
    EXPECT_GE(w->lastOutput()->result.luminance.width, 32);
    mouse(ed, QEvent::MouseButtonRelease, p + QPointF(0, -30), Qt::LeftButton, Qt::NoButton);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_GE(fulls, 1);
    EXPECT_EQ(w->lastOutput()->result.luminance.width, 128);
    QObject::disconnect(c);
}

// Every change that needs a new full frame shows a smaller, coarser image of it first (then the full
// one), for the operator, the display, the image size and a wheel zoom; the preview is at most a
// third of the full size.
TEST_F(MainWindowTest, EveryChangeShowsAPreviewBeforeTheFullFrame) {
    std::vector<std::pair<bool, int>> shown;  // (preview, width) of each image, in order
    auto c = QObject::connect(w.get(), &MainWindow::imageUpdated, [&](bool preview) {
        shown.emplace_back(preview, w->lastOutput()->result.luminance.width);
    });
    const auto expectPreviewThenFull = [&](const char* what) {
        ASSERT_TRUE(waitForFullRender(*w)) << what;
        ASSERT_GE(shown.size(), 2u) << what;
        EXPECT_TRUE(shown.front().first) << what << ": the first image shown is a preview";
        EXPECT_LE(shown.front().second, std::max(32, w->renderSize() / 3)) << what;
        EXPECT_FALSE(shown.back().first) << what << ": then the full frame";
        EXPECT_EQ(shown.back().second, w->renderSize()) << what;
        shown.clear();
    };
    w->setOperator(Operator::SumValue);
    expectPreviewThenFull("operator change");
    w->setProfile("hdr-led-8500");
    expectPreviewThenFull("display change");
    w->setRenderSize(160);
    expectPreviewThenFull("image size change");
    QWheelEvent wheel(QPointF(50, 50), w->renderView()->mapToGlobal(QPointF(50, 50)), QPoint(), QPoint(0, 120),
                      Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(w->renderView(), &wheel);
    expectPreviewThenFull("wheel zoom");
    QObject::disconnect(c);
}

TEST_F(MainWindowTest, TheRenderSizeFollowsTheViewUntilTheUserFixesIt) {
    RenderView* view = w->renderView();
    const auto fitted = [&] {
        const double side = std::min(view->width(), view->height()) * view->devicePixelRatioF();
        return std::clamp(int(std::ceil(side / 16.0)) * 16, 64, 2048);
    };
    w->setRenderSizeFollowsView(true);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_TRUE(w->renderSizeFollowsView());
    EXPECT_EQ(w->renderSize(), fitted());
    EXPECT_EQ(w->lastOutput()->result.luminance.width, fitted()) << "one image pixel per device pixel";
    const int before = w->renderSize();
    w->resize(1000, 700);
    ASSERT_TRUE(waitFor([&] { return w->renderSize() != before; }, 5000)) << "a smaller view, a smaller render";
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->renderSize(), fitted());
    EXPECT_EQ(w->lastOutput()->result.luminance.width, fitted());
    // A size the user sets stays, whatever the view does.
    w->setRenderSize(144);
    EXPECT_FALSE(w->renderSizeFollowsView());
    w->resize(1400, 900);
    QTest::qWait(600);  // past the resize coalescing
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->renderSize(), 144);
    EXPECT_EQ(w->lastOutput()->result.luminance.width, 144);
}

// Ctrl+Z / Ctrl+Shift+Z step back and forth through the reader's choices — a TF edit, an operator,
// a rotation — and each step renders the restored view.
TEST_F(MainWindowTest, UndoAndRedoRestoreTheTfTheOperatorAndTheCamera) {
    const TransferFunction tf0 = w->userTf();
    const Camera cam0 = w->renderView()->camera();
    dragPoint(w->tfEditor(), 1, QPointF(0, -40));
    ASSERT_TRUE(waitForFullRender(*w));
    const TransferFunction tf1 = w->userTf();
    ASSERT_FALSE(tf1 == tf0);
    w->setOperator(Operator::MaxValue);
    ASSERT_TRUE(waitForFullRender(*w));
    Camera turned = w->renderView()->camera();
    turned.azimuth_deg += 40;
    w->renderView()->setCamera(turned);
    ASSERT_TRUE(waitForFullRender(*w));

    w->activateWindow();  // shortcuts go to the active window
    ASSERT_TRUE(QTest::qWaitForWindowActive(w.get()));
    const auto press = [&](QKeySequence keys) {
        QTest::keySequence(w.get(), keys);
        ASSERT_TRUE(waitForFullRender(*w));
    };
    ASSERT_TRUE(w->canUndoView());
    press(QKeySequence(Qt::CTRL | Qt::Key_Z));  // the rotation
    EXPECT_EQ(w->renderView()->camera().azimuth_deg, cam0.azimuth_deg);
    EXPECT_EQ(w->lastOutput()->camera.azimuth_deg, cam0.azimuth_deg) << "the restored view is rendered";
    EXPECT_EQ(w->currentOperator(), Operator::MaxValue);
    press(QKeySequence(Qt::CTRL | Qt::Key_Z));  // the operator
    EXPECT_EQ(w->currentOperator(), Operator::Dvr);
    EXPECT_EQ(w->lastOutput()->op, Operator::Dvr);
    EXPECT_TRUE(w->userTf() == tf1);
    press(QKeySequence(Qt::CTRL | Qt::Key_Z));  // the TF edit
    EXPECT_TRUE(w->userTf() == tf0);
    EXPECT_TRUE(w->tfEditor()->transferFunction() == tf0) << "the editor shows the restored TF";
    EXPECT_FALSE(w->canUndoView());
    press(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
    EXPECT_TRUE(w->userTf() == tf1);
    press(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
    EXPECT_EQ(w->currentOperator(), Operator::MaxValue);
    press(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
    EXPECT_EQ(w->renderView()->camera().azimuth_deg, turned.azimuth_deg);
    EXPECT_FALSE(w->canRedoView());
    // A new change after an undo starts a new branch: redo has nothing left.
    press(QKeySequence(Qt::CTRL | Qt::Key_Z));
    w->setOperator(Operator::SumValue);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_FALSE(w->canRedoView());
}

// A max render's projected maxima hold only for its cuts: a new crop is rendered, not the TF re-applied
// to maxima of the uncut volume.
TEST_F(MainWindowTest, ACropOfAMaxRenderIsRenderedAgain) {
    w->setOperator(Operator::MaxValue);
    ASSERT_TRUE(waitForFullRender(*w));
    const auto before = w->lastOutput();
    auto* crop = w->findChild<QCheckBox*>("cropCheck");
    auto* xHi = w->findChild<QDoubleSpinBox*>("cropxHi");
    auto* xLo = w->findChild<QDoubleSpinBox*>("cropxLo");
    ASSERT_TRUE(crop && xHi && xLo);
    xHi->setValue((xLo->value() + xHi->value()) / 2);
    crop->setChecked(true);
    ASSERT_TRUE(waitForFullRender(*w));
    const auto after = w->lastOutput();
    EXPECT_FALSE(after->reusedMaxima);
    ASSERT_TRUE(after->cuts.crop.has_value());
    size_t changed = 0;
    for (size_t i = 0; i < after->result.hit.size(); ++i) changed += after->result.hit[i] != before->result.hit[i];
    EXPECT_GT(changed, after->result.hit.size() / 20) << "half of the head is cut away: fewer rays hit it";
}

TEST_F(MainWindowTest, UndoRestoresTheCutsAndTheirControls) {
    auto* crop = w->findChild<QCheckBox*>("cropCheck");
    auto* xHi = w->findChild<QDoubleSpinBox*>("cropxHi");
    auto* xLo = w->findChild<QDoubleSpinBox*>("cropxLo");
    ASSERT_TRUE(crop && xHi && xLo);
    const double full = xHi->value();
    crop->setChecked(true);
    ASSERT_TRUE(waitForFullRender(*w));
    xHi->setValue((xLo->value() + full) / 2);
    ASSERT_TRUE(waitForFullRender(*w));
    const Cuts cropped = w->lastOutput()->cuts;
    ASSERT_TRUE(cropped.crop.has_value());
    w->undoView();  // the half box
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(xHi->value(), full);
    EXPECT_TRUE(crop->isChecked());
    w->undoView();  // the crop box turned on
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_FALSE(crop->isChecked());
    EXPECT_TRUE(w->lastOutput()->cuts.empty()) << "the restored view is rendered without cuts";
    w->redoView();
    w->redoView();
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_TRUE(crop->isChecked());
    EXPECT_EQ(xHi->value(), cropped.crop->hi[0]);
    EXPECT_TRUE(w->lastOutput()->cuts == cropped);
}

TEST_F(MainWindowTest, TheCancelButtonStopsARender) {
    const auto before = w->lastOutput();
    int updates = 0;
    auto c = QObject::connect(w.get(), &MainWindow::imageUpdated, [&](bool) { ++updates; });
    w->setRenderSize(1536);  // seconds of work on two cores
    ASSERT_TRUE(w->rendering());
    auto* cancel = w->findChild<QPushButton*>("cancelRenderButton");
    ASSERT_TRUE(cancel);
    cancel->click();
    ASSERT_TRUE(waitFor([&] { return !w->rendering(); }));
    QCoreApplication::processEvents();
    EXPECT_EQ(updates, 0) << "a cancelled render is never shown";
    EXPECT_EQ(w->lastOutput(), before);
    QObject::disconnect(c);
}

TEST_F(MainWindowTest, RotatingTheViewChangesTheCameraWithPreviews) {
    RenderView* v = w->renderView();
    const QPointF c = v->rect().center();
    mouse(v, QEvent::MouseButtonPress, c, Qt::LeftButton, Qt::LeftButton);
    mouse(v, QEvent::MouseMove, c + QPointF(60, 20), Qt::NoButton, Qt::LeftButton);
    EXPECT_DOUBLE_EQ(v->camera().azimuth_deg, -30.0);
    EXPECT_DOUBLE_EQ(v->camera().elevation_deg, 10.0);
    ASSERT_TRUE(waitFor([&] { return w->lastOutput()->preview; }));
    mouse(v, QEvent::MouseButtonRelease, c + QPointF(60, 20), Qt::LeftButton, Qt::NoButton);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_DOUBLE_EQ(w->lastOutput()->camera.azimuth_deg, -30.0);
    v->resetCamera();
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_DOUBLE_EQ(w->lastOutput()->camera.azimuth_deg, 0.0);
}

TEST_F(MainWindowTest, HistogramEqualizationInDataAndImageSpace) {
    // Sum: data space, the library's equalization of the operand histogram simplified to the editable
    // curve (at most kEditableTfPoints points), whose error against the exact one is stated.
    w->setOperator(Operator::SumValue);
    ASSERT_TRUE(waitForFullRender(*w));
    w->applyHistogramEqualization();
    ASSERT_TRUE(waitForFullRender(*w));
    DerivedFields fields(std::make_shared<Volume>(*w->volume()));
    const auto exact = jndHistogramEqualize(fields, Operand::Value, w->profile());
    const SimplifiedCurve expected = simplifyCurve(exact.level, kEditableTfPoints);
    ASSERT_LE(w->userTf().level.points.size(), size_t(kEditableTfPoints));
    ASSERT_EQ(w->userTf().level.points.size(), expected.curve.points.size());
    for (size_t i = 0; i < expected.curve.points.size(); ++i)
        EXPECT_NEAR(w->userTf().level.points[i].y, expected.curve.points[i].y, 1e-9) << i;
    ASSERT_TRUE(w->lastEqualize().has_value());
    const CurveDifference d = curveDifference(w->userTf().level, exact.level, exact.level.points.front().x, exact.level.points.back().x);
    EXPECT_NEAR(w->lastEqualize()->maxJnd, d.max, 1e-9);
    EXPECT_NEAR(w->lastEqualize()->meanJnd, d.mean, 1e-9);
    EXPECT_EQ(w->lastEqualize()->exactPoints, exact.level.points.size());
    // The phantom's exact equalization is within 3 JND of the editable one (auto_tf_test states 1.8).
    EXPECT_LT(w->lastEqualize()->maxJnd, 3.0);
    EXPECT_NE(w->statusBar()->currentMessage().indexOf(QString::number(w->lastEqualize()->maxJnd, 'f', 1) + " JND"), -1)
        << w->statusBar()->currentMessage().toStdString();

    // Max: image space, the equalization of the projected maxima of the view on screen, simplified
    // the same way; the image then shows each pixel at the editable curve's level of its projected
    // maximum (within 0.25 JND).
    w->setOperator(Operator::MaxValue);
    ASSERT_TRUE(waitForFullRender(*w));
    const auto view = w->lastOutput();
    w->applyHistogramEqualization();
    ASSERT_TRUE(waitForFullRender(*w));
    const auto projected = simplifyCurve(jndHistogramEqualizeProjected(view->result, Operand::Value, w->profile()).level,
                                         kEditableTfPoints).curve;
    ASSERT_EQ(w->userTf().level.points.size(), projected.points.size());
    for (size_t i = 0; i < projected.points.size(); ++i)
        EXPECT_NEAR(w->userTf().level.points[i].y, projected.points[i].y, 1e-9) << i;
    auto out = w->lastOutput();
    size_t hits = 0;
    for (size_t i = 0; i < out->result.hit.size(); ++i) {
        if (!out->result.hit[i]) continue;
        ++hits;
        const double want = projected(view->result.projected.data[i]);
        ASSERT_NEAR(out->tables.levelOf(out->result.luminance.data[i]), want, 0.25) << "pixel " << i;
    }
    EXPECT_GT(hits, 1000u);
    screenshot("viewer_main_mip_equalized.png");
}

TEST_F(MainWindowTest, FocusPlusContextUsesTheBudgetSlider) {
    w->setFocusContext(true);
    ASSERT_TRUE(waitForFullRender(*w));
    auto out = w->lastOutput();
    ASSERT_TRUE(out->tf.context.has_value());
    EXPECT_DOUBLE_EQ(out->tf.context->budget, 400.0) << "the paper's default context budget";
    EXPECT_TRUE(out->tables.context);
    // The focus is mapped into budget … jnd_steps: the user TF's top lands at the top.
    EXPECT_NEAR(out->tf.level.points.back().y, w->profile().jndSteps(), 1e-6);
    screenshot("viewer_main_focus_context.png");
    w->setContextBudget(200);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_DOUBLE_EQ(w->lastOutput()->tf.context->budget, 200.0);
    w->setFocusContext(false);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_FALSE(w->lastOutput()->tf.context.has_value());
}

TEST_F(MainWindowTest, TheFocusIsPickedByHuRangeOnTheHistogramOrFromOtsu) {
    ASSERT_TRUE(w->volume()->values_hu) << "the synthetic head is in HU";
    w->setFocusContext(true);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_FALSE(w->focusRange()) << "the paper's choice until a range is picked";
    // The Otsu suggestion is the dense class above dvrAutoTf's second threshold, up to the top.
    const auto otsu = w->otsuFocus();
    ASSERT_TRUE(otsu);
    EXPECT_DOUBLE_EQ(otsu->lo, dvrAutoTf(*w->fields(), w->profile()).t2);
    auto* useOtsu = w->findChild<QPushButton*>("useOtsuButton");
    ASSERT_TRUE(useOtsu && useOtsu->isEnabled());
    useOtsu->click();
    ASSERT_TRUE(waitForFullRender(*w));
    ASSERT_EQ(w->focusRange(), otsu);
    EXPECT_EQ(w->tfEditor()->focusRange(), otsu) << "drawn on the histogram";
    // The render's TF: context (0) below the range, the focus (at least the budget) inside it.
    const TransferFunction& bound = w->lastOutput()->tf;
    ASSERT_TRUE(bound.context);
    EXPECT_EQ(bound.level(otsu->lo - 1), 0.0);
    EXPECT_GE(bound.level(0.5 * (otsu->lo + otsu->hi)), w->contextBudget());
    EXPECT_TRUE(w->findChild<QLabel*>("focusRangeLabel")->text().contains("HU"));
    // A drag across the editor's histogram: its pixels to HU through the plot's geometry.
    TfEditor* ed = w->tfEditor();
    const QRectF r = ed->plotRect();
    const double x0 = r.left() + 0.2 * r.width(), x1 = r.left() + 0.35 * r.width();
    for (double edge : {otsu->lo, otsu->hi}) ASSERT_GT(std::abs(ed->toWidget(edge, 0).x() - x0), 10) << "a new span, not an edge";
    // A height where no control point is within reach of the press (a point would be dragged instead).
    double y = -1;
    for (double c = r.top() + 2; c < r.bottom() && y < 0; c += 3) {
        bool clear = true;
        for (int i = 0; i < ed->pointCount(); ++i)
            clear = clear && QLineF(ed->pointPosition(i), QPointF(x0, c)).length() > 12;
        if (clear) y = c;
    }
    ASSERT_GE(y, 0);
    const Histogram& h = ed->histogram();
    auto huAt = [&](double px) { return h.lo + (px - r.left()) / r.width() * (h.hi - h.lo); };
    QTest::mousePress(ed, Qt::LeftButton, {}, QPointF(x0, y).toPoint());
    QMouseEvent move(QEvent::MouseMove, QPointF(x1, y).toPoint(), ed->mapToGlobal(QPointF(x1, y).toPoint()), Qt::NoButton,
                     Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(ed, &move);
    QTest::mouseRelease(ed, Qt::LeftButton, {}, QPointF(x1, y).toPoint());
    ASSERT_TRUE(waitForFullRender(*w));
    ASSERT_TRUE(w->focusRange());
    EXPECT_NEAR(w->focusRange()->lo, huAt(std::round(x0)), 1e-6);
    EXPECT_NEAR(w->focusRange()->hi, huAt(std::round(x1)), 1e-6);
    EXPECT_GE(w->lastOutput()->tf.level(0.5 * (w->focusRange()->lo + w->focusRange()->hi)), w->contextBudget());
    screenshot("viewer_main_focus_range.png");
    // Undo steps back to the Otsu range; the paper's choice in one click.
    w->undoView();
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_EQ(w->focusRange(), otsu);
    w->findChild<QPushButton*>("wholeTfFocusButton")->click();
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_FALSE(w->focusRange());
}

TEST_F(MainWindowTest, ExposureAndToneMapChangeOnlyThePreview) {
    const auto id = w->lastOutput()->id;
    w->setToneMap(ToneMap::LogLinear);
    w->setExposure(0);
    const double g0 = meanGrey(w->displayedImage());
    w->setExposure(2);
    const double g2 = meanGrey(w->displayedImage());
    w->setExposure(4);
    const double g4 = meanGrey(w->displayedImage());
    EXPECT_LT(g0, g2);
    EXPECT_LT(g2, g4);
    w->setToneMap(ToneMap::JndRange);
    const double gj = meanGrey(w->displayedImage());
    EXPECT_NE(gj, g4);
    EXPECT_EQ(w->lastOutput()->id, id) << "exposure and tone map do not render again";
    w->setToneMap(ToneMap::LogLinear);
    w->setExposure(2);
    screenshot("viewer_main_exposure_plus2.png");
}

TEST_F(MainWindowTest, OutputWindowShowsTheDisplayProfileOutput) {
    // Dual modulation: the panel drive image at the render's size, and the backlight drive values.
    OutputWindow* out = w->openOutputWindow(0);
    ASSERT_TRUE(out);
    ASSERT_TRUE(waitFor([&] { return !out->image().isNull(); }, 30000));
    EXPECT_TRUE(out->isVisible());
    EXPECT_EQ(out->image().width(), 128);
    EXPECT_FALSE(out->backlight().isNull());
    EXPECT_TRUE(out->grab().save(viewer_test::artifactPath("viewer_output_window_dual.png")));
    // The backlight window: the backlight drive values 1:1 at the backlight's raster.
    OutputWindow* bl = w->openBacklightWindow(0);
    ASSERT_TRUE(waitFor([&] { return !bl->image().isNull(); }, 30000));
    {
        const DisplayFrame dual = presentFrame(w->lastOutput()->result.luminance, w->profile());
        ASSERT_EQ(bl->image().width(), dual.backlight_cols);
        ASSERT_EQ(bl->image().height(), dual.backlight_rows);
        ASSERT_EQ(w->profile().spec().backlight->drive_bits, 8);
        for (int y = 0; y < dual.backlight_rows; y += 31)
            for (int x = 0; x < dual.backlight_cols; x += 29)
                ASSERT_EQ(bl->image().constScanLine(y)[x], dual.backlight_drive[size_t(y) * dual.backlight_cols + x]);
    }
    bl->close();

    // HDR10: PQ code values, exactly those of the display processing, 10 bits per channel on a
    // 10-bit screen; on an 8-bit one the window's ordered dither of them (hdr/screen_levels.h).
    w->setProfile("hdr10-pq-1000");
    ASSERT_TRUE(waitForFullRender(*w));
    ASSERT_TRUE(waitFor([&] { return out->codeBits() == 10 && !out->image().isNull(); }, 30000));
    const DisplayFrame frame = presentFrame(w->lastOutput()->result.luminance, w->profile());
    const QImage& img = out->image();
    const bool deep = out->screenBits() >= 10;
    ASSERT_EQ(img.format(), deep ? QImage::Format_RGB30 : QImage::Format_Grayscale8);
    const auto levels = toScreenLevels(frame.panel_drive, frame.width, frame.height, 10, deep ? 10 : 8, ScreenDither::Ordered);
    for (int y = 0; y < img.height(); y += 7)
        for (int x = 0; x < img.width(); x += 7) {
            const size_t i = size_t(y) * img.width() + x;
            if (deep) {
                const quint32 px = reinterpret_cast<const quint32*>(img.constScanLine(y))[x];
                ASSERT_EQ(px & 0x3FF, frame.panel_drive[i]) << x << "," << y;
            } else {
                ASSERT_EQ(img.constScanLine(y)[x], levels[i]) << x << "," << y;
            }
        }
    EXPECT_TRUE(out->screenNote().contains(deep ? "10 of 10 bits reach this screen" : "8 of 10 bits reach this screen"))
        << out->screenNote().toStdString();
    EXPECT_TRUE(w->outputStatus().contains("hdr10-pq-1000")) << w->outputStatus().toStdString();
    if (!deep) {  // both choices' JND error, in the status line's tooltip
        EXPECT_TRUE(w->outputStatusLabel()->toolTip().contains("JND error per 8×8 box")) << w->outputStatusLabel()->toolTip().toStdString();
    }
    EXPECT_TRUE(w->outputStatus().contains(QString("depth %1").arg(out->screen()->depth()))) << w->outputStatus().toStdString();
    {
        // The saved report says what reaches this screen.
        const QString dir = viewer_test::tempDir();
        const auto report = nlohmann::json::parse(w->savePresentOutputs(dir).toStdString());
        ASSERT_TRUE(report.contains("screen")) << report.dump();
        EXPECT_EQ(report["screen"]["bits_reaching"], deep ? 10 : 8);
        EXPECT_EQ(report["screen"]["depth"], out->screen()->depth());
        if (!deep) {
            EXPECT_EQ(report["screen"]["note"], "8 of 10 bits reach this screen");
            EXPECT_EQ(report["screen"]["dither"], "ordered");
            // Per 8 × 8 box the dither's error is below nearest's.
            EXPECT_LT(report["screen"]["jnd_error"]["ordered"]["box"]["mean"].get<double>(),
                      report["screen"]["jnd_error"]["nearest"]["box"]["mean"].get<double>());
        }
    }
    out->close();
}

TEST_F(MainWindowTest, SavesExrPngAndTheDisplayOutputs) {
    const std::filesystem::path dir = viewer_test::tempDir().toStdString();
    w->saveLuminanceExr(QString::fromStdString((dir / "l.exr").string()));
    const ExrImage exr = readExr(dir / "l.exr");
    ASSERT_EQ(exr.luminance.pixels(), w->lastOutput()->result.luminance.pixels());
    for (size_t i = 0; i < exr.luminance.pixels(); i += 37)
        EXPECT_FLOAT_EQ(exr.luminance.data[i], w->lastOutput()->result.luminance.data[i]);
    w->savePreviewPng(QString::fromStdString((dir / "p.png").string()));
    EXPECT_EQ(QImage(QString::fromStdString((dir / "p.png").string())).width(), 128);
    const QString report = w->savePresentOutputs(QString::fromStdString((dir / "present").string()));
    EXPECT_TRUE(report.contains("jnd_error")) << report.toStdString();
    for (const char* f : {"backlight.png", "panel.png", "simulated.exr", "jnd_error.exr", "report.json", "luminance.exr"})
        EXPECT_TRUE(std::filesystem::exists(dir / "present" / f)) << f;
    EXPECT_TRUE(std::filesystem::exists(dir / "present" / ".hdrvr-result")) << "written as one output set";
    // The command line's rule: a folder with other files is refused unless asked to write into it.
    std::filesystem::create_directories(dir / "mine");
    std::ofstream(dir / "mine" / "notes.txt") << "the user's own";
    EXPECT_TRUE(w->savePresentOutputs(QString::fromStdString((dir / "mine").string())).isEmpty());
    EXPECT_TRUE(w->lastError().contains("notes.txt")) << w->lastError().toStdString();
    EXPECT_FALSE(std::filesystem::exists(dir / "mine" / "report.json"));
    EXPECT_FALSE(w->savePresentOutputs(QString::fromStdString((dir / "mine").string()), true).isEmpty());
    EXPECT_TRUE(std::filesystem::exists(dir / "mine" / "report.json"));
    EXPECT_TRUE(std::filesystem::exists(dir / "mine" / "notes.txt"));
    // A link where a file is saved is replaced, never written through.
    std::ofstream(dir / "victim.txt") << "precious";
    std::filesystem::create_symlink(dir / "victim.txt", dir / "linked.png");
    w->savePreviewPng(QString::fromStdString((dir / "linked.png").string()));
    EXPECT_FALSE(std::filesystem::is_symlink(dir / "linked.png"));
    EXPECT_EQ(QImage(QString::fromStdString((dir / "linked.png").string())).width(), 128);
    std::ifstream victim(dir / "victim.txt");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(victim), {}), "precious");
    // An unwritable place is an error message, not a crash.
    w->saveLuminanceExr("/proc/hdrvr-no-such-dir/l.exr");
    EXPECT_FALSE(w->lastError().isEmpty());
    w->savePreviewPng("/proc/hdrvr-no-such-dir/p.png");
    EXPECT_TRUE(w->lastError().contains("/proc/hdrvr-no-such-dir/p.png")) << w->lastError().toStdString();
}

TEST_F(MainWindowTest, NoPatientIdentityInTheTitleUnlessAskedFor) {
    EXPECT_FALSE(w->windowTitle().contains("DOE")) << w->windowTitle().toStdString();
    EXPECT_FALSE(w->windowTitle().contains("PID-4711"));
    w->setShowPatientIdentity(true);
    EXPECT_TRUE(w->windowTitle().contains("DOE^JANE"));
    w->setShowPatientIdentity(false);
    EXPECT_FALSE(w->windowTitle().contains("DOE"));
}

TEST_F(MainWindowTest, SettingsPersistAcrossSessions) {
    w->setProfile("hdr-led-8500");
    w->setOperator(Operator::MaxGradient);
    w->setExposure(1.5);
    w->close();
    w.reset();
    MainWindow again;
    EXPECT_EQ(again.profile().name(), "hdr-led-8500");
    EXPECT_EQ(again.currentOperator(), Operator::MaxGradient);
    EXPECT_DOUBLE_EQ(again.exposure(), 1.5);
}

// Beside the output settings: the factorization choice and the display check of the last full render,
// the same figures as the display processing gives (p99 to the label's 2 decimals).
TEST_F(MainWindowTest, DisplayCheckShowsTheFactorizationAndItsError) {
    w->setProfile("hdr-led-8500");
    ASSERT_TRUE(waitForFullRender(*w));
    auto* box = w->findChild<QComboBox*>("factorizationBox");
    auto* check = w->findChild<QLabel*>("displayCheck");
    ASSERT_TRUE(box && check);
    EXPECT_TRUE(box->isEnabled()) << "dual modulation: the factorization can be chosen";
    ASSERT_TRUE(waitFor([&] { return check->text().contains("jnd-optimal"); }, 30000)) << check->text().toStdString();
    PresentOptions o;
    const DisplayFrame opt = presentFrame(w->lastOutput()->result.luminance, w->profile(), o);
    EXPECT_TRUE(check->text().contains(QString::number(opt.jnd_error_stats.p99, 'f', 2))) << check->text().toStdString();
    EXPECT_EQ(check->text().contains("Warning"), !opt.warnings.empty()) << check->text().toStdString();
    box->setCurrentIndex(box->findData("seetzen"));
    ASSERT_TRUE(waitFor([&] { return check->text().contains("seetzen"); }, 30000)) << check->text().toStdString();
    o.factorization = FactorizationMethod::Seetzen;
    const DisplayFrame ref = presentFrame(w->lastOutput()->result.luminance, w->profile(), o);
    EXPECT_TRUE(check->text().contains(QString::number(ref.jnd_error_stats.p99, 'f', 2))) << check->text().toStdString();
    screenshot("viewer_display_check.png");
    w->setProfile("lcd-medical-800");
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_FALSE(box->isEnabled()) << "no backlight to factorize on an sdr display";
}

// Changes faster than the display processing: the GUI never waits for it, and the check shows the
// last frame's figures once the changes stop (a display change that dropped the frame it was asked
// for crashed once).
TEST_F(MainWindowTest, TheDisplayCheckKeepsUpWithChangesFasterThanItsProcessing) {
    auto* check = w->findChild<QLabel*>("displayCheck");
    ASSERT_TRUE(check);
    for (int i = 0; i < 6; ++i) {
        w->setProfile(i % 2 ? "hdr-projector-2700" : "hdr-led-8500");
        QTest::qWait(i * 15);  // caught at different stages of render and processing
    }
    ASSERT_TRUE(waitForFullRender(*w));
    ASSERT_EQ(w->profile().name(), "hdr-projector-2700");
    PresentOptions o;
    const DisplayFrame f = presentFrame(w->lastOutput()->result.luminance, w->profile(), o);
    const QString want = QString::number(f.jnd_error_stats.p99, 'f', 2);
    EXPECT_TRUE(waitFor([&] { return check->text().startsWith("p99 " + want + " JND"); }, 30000))
        << check->text().toStdString() << " (want p99 " << want.toStdString() << ")";
}

TEST_F(MainWindowTest, ChangingTheDisplayKeepsTheTfsFractionOfTheBudget) {
    const double before = w->userTf().level.points.back().y / w->profile().jndSteps();
    w->setProfile("lcd-desktop-300");
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_NEAR(w->userTf().level.points.back().y / w->profile().jndSteps(), before, 1e-12);
    EXPECT_LE(w->lastOutput()->tables.peak_cd_m2, w->profile().maxLuminance().cd_m2 + 1e-9);
}

TEST_F(MainWindowTest, ChangingTheDisplayKeepsThePresetShadingLimitsFractionOfTheBudget) {
    // A preset's shading limit is a fraction of the display's JND steps: on another display it is the
    // same fraction of that display's steps (a limit kept in JND would shade a 300 cd/m² desktop's
    // image with the 2700 cd/m² projector's count). The checkbox label says the new count.
    Preset p = parsePreset(R"({"operator": "dvr", "level": [[0, 0], [1000, 0.8]], "shading": {"limit_fraction": 0.2}})",
                           "inline");
    w->applyPreset(p);
    ASSERT_TRUE(waitForFullRender(*w));
    EXPECT_NEAR(w->shadingLimitJnd(), 0.2 * w->profile().jndSteps(), 1e-9);
    for (const char* name : {"lcd-desktop-300", "hdr-led-8500", "hdr-projector-2700"}) {
        w->setProfile(name);
        ASSERT_TRUE(waitForFullRender(*w)) << name;
        EXPECT_NEAR(w->shadingLimitJnd(), p.shadingLimitJnd(w->profile()), 1e-9) << name;
        EXPECT_NEAR(w->renderSettings(false).shading.limit_jnd, 0.2 * w->profile().jndSteps(), 1e-9) << name;
        EXPECT_TRUE(w->renderSettings(false).shading.enabled) << name;
        auto* box = w->findChild<QCheckBox*>("shadingBox");
        ASSERT_TRUE(box);
        EXPECT_TRUE(box->text().contains(QString::number(0.2 * w->profile().jndSteps(), 'f', 0))) << box->text().toStdString();
    }
}

}  // namespace

#ifdef HDRVR_VIEWER_VTK
namespace {
TEST_F(MainWindowTest, TheVtkGpuRendererAgreesWithTheCpuReferenceInTheViewer) {
    w->setRenderSize(64);
    w->setOperator(Operator::MaxValue);
    ASSERT_TRUE(waitForFullRender(*w));
    const auto cpu = w->lastOutput();
    EXPECT_EQ(cpu->renderer, "cpu-raycaster");
    w->setRenderer("vtk-gpu");
    ASSERT_TRUE(waitFor([&] { return w->lastOutput()->renderer == "vtk-gpu" || !w->lastError().isEmpty(); }, 120000));
    ASSERT_TRUE(w->lastError().isEmpty()) << w->lastError().toStdString();
    ASSERT_TRUE(waitForFullRender(*w, 120000));
    const auto gpu = w->lastOutput();
    ASSERT_EQ(gpu->renderer, "vtk-gpu");
    // The GPU frame is the hosted view's (at the view's size): the CPU reference of the same scene,
    // camera and settings, rendered here.
    const RenderResult ref = CpuRaycaster().render(*w->fields(), gpu->tables, gpu->camera, w->renderSettings(false));
    const auto jc = jndImage(ref.luminance), jg = jndImage(gpu->result.luminance);
    ASSERT_EQ(jc.size(), jg.size());
    std::vector<double> d(jc.size());
    for (size_t i = 0; i < d.size(); ++i) d[i] = std::abs(jc[i] - jg[i]);
    std::sort(d.begin(), d.end());
    EXPECT_LT(d[d.size() / 2], 0.5) << "median |ΔJND| between the GPU path and the CPU reference";
    EXPECT_PRED_FORMAT2(hdrvr::test::jndP99Below, compareInJnd(gpu->result.luminance, ref.luminance), 1.0)
        << "p99 |ΔJND| (the GPU path's bound)";
    screenshot("viewer_main_vtk_gpu_mip.png");
    w->setRenderer("cpu-raycaster");
    ASSERT_TRUE(waitForFullRender(*w));
}
}  // namespace
#endif
