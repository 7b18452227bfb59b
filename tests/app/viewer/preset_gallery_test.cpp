// Presets → Gallery… in the real main window on the built-in phantom: a thumbnail per preset, rendered
// in the background (the GUI's event loop keeps running while they render), different from each other,
// shown as the main image is; a click applies that preset, undoably, and the gallery highlights it.
// A screenshot goes to build/artifacts/viewer_preset_gallery.png.
#include "qt_test_env.h"

#include "app/resources.h"
#include "app/viewer/display_image.h"
#include "app/viewer/main_window.h"
#include "app/viewer/preset_gallery.h"

#include <QAction>
#include <QDockWidget>
#include <QListWidget>
#include <QSettings>
#include <QTest>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;
using viewer_test::waitForFullRender;

namespace {

// Mean |difference| of two images of one size over their pixels and R, G, B (0 … 255): a hue counts
// as much as a level (ct-angio-dvr is ct-bone-dvr's bone with red vessels).
double meanRgbDifference(const QImage& a, const QImage& b) {
    double sum = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
            sum += std::abs(qRed(p) - qRed(q)) + std::abs(qGreen(p) - qGreen(q)) + std::abs(qBlue(p) - qBlue(q));
        }
    return sum / (3.0 * a.width() * a.height());
}

TEST(PresetGallery, ThumbnailsOfEveryPresetRenderInTheBackgroundAndAClickAppliesOne) {
    QSettings().clear();
    MainWindow w;
    w.resize(1700, 1000);
    w.setRenderSize(128);
    w.show();
    w.openDefaultVolume();
    ASSERT_TRUE(waitForFullRender(w));
    const auto presets = listPresets(app::presetFolders());
    ASSERT_GE(presets.size(), 7u) << "the built-in presets of resources/presets";

    // The event loop's longest pause while the thumbnails render: a timer asking for a tick every
    // 5 ms. Rendering on the GUI thread would stall it for a whole thumbnail at least.
    viewer_test::EventLoopGaps gaps;
    gaps.start();

    auto* action = w.findChild<QAction*>("presetGalleryAction");
    ASSERT_TRUE(action) << "Presets → Gallery…";
    action->trigger();
    PresetGallery* gallery = w.presetGallery();
    ASSERT_TRUE(gallery);
    ASSERT_EQ(gallery->count(), int(presets.size())) << "one thumbnail per preset";
    EXPECT_EQ(gallery->renderedCount(), 0) << "opening the gallery renders nothing on the GUI thread";
    EXPECT_TRUE(gallery->rendering());
    ASSERT_TRUE(waitFor([&] { return !gallery->rendering(); }, 180000));
    gaps.stop();
    const double wallMs = gaps.elapsedMs(), longestGapMs = gaps.longestGapMs();
    const int ticks = gaps.ticks();

    for (int i = 0; i < gallery->count(); ++i) {
        SCOPED_TRACE(gallery->entry(i).preset.name);
        EXPECT_TRUE(gallery->failure(i).isEmpty()) << gallery->failure(i).toStdString();
        ASSERT_TRUE(gallery->rendered(i));
        const QImage t = gallery->thumbnail(i);
        ASSERT_EQ(t.width(), PresetGallery::kThumbnailPixels);
        ASSERT_EQ(t.height(), PresetGallery::kThumbnailPixels);
        EXPECT_EQ(gallery->rendered(i)->op, gallery->entry(i).preset.op) << "rendered with the preset's operator";
        EXPECT_EQ(gallery->rendered(i)->profile.get(), &w.profile()) << "on the current display";
        // Shown as the main image is: the luminance through the preview screen's tone map.
        const auto& r = gallery->rendered(i)->result;
        EXPECT_EQ(t, previewImage(r.luminance, r.a_star, r.b_star, w.screenProfile(), ToneMap::LogLinear, w.exposure()));
        EXPECT_GT(meanGrey(t), 1.0) << "something of the phantom is seen";
    }
    // Different looks give different thumbnails: every pair differs by a mean of at least 0.5 of 255
    // per pixel and channel (the closest pair of the phantom's presets is printed).
    double closest = 1e9;
    std::string closestPair;
    for (int i = 0; i < gallery->count(); ++i)
        for (int j = i + 1; j < gallery->count(); ++j) {
            const double d = meanRgbDifference(gallery->thumbnail(i), gallery->thumbnail(j));
            if (d < closest) {
                closest = d;
                closestPair = gallery->entry(i).preset.name + " / " + gallery->entry(j).preset.name;
            }
            EXPECT_NE(gallery->thumbnail(i), gallery->thumbnail(j))
                << gallery->entry(i).preset.name << " and " << gallery->entry(j).preset.name << " look the same";
        }
    double longestThumbMs = 0;
    for (int i = 0; i < gallery->count(); ++i) longestThumbMs = std::max(longestThumbMs, gallery->rendered(i)->seconds * 1e3);
    std::printf("gallery: %d thumbnails in %.0f ms wall (worker %.0f ms, longest %.0f ms); event loop %d ticks, "
                "longest gap %.0f ms; closest pair %s, mean RGB difference %.2f\n",
                gallery->count(), wallMs, gallery->renderSeconds() * 1e3, longestThumbMs, ticks, longestGapMs,
                closestPair.c_str(), closest);
    EXPECT_GT(closest, 0.5) << closestPair;
    // A thumbnail rendered on the GUI thread would stall the loop for at least that thumbnail's render;
    // here the GUI thread only tone maps each one (128² px). Measured: 77 ms longest gap while other
    // builds loaded both cores (thumbnails 100–400 ms each); 250 ms leaves room for such load.
    EXPECT_LT(longestGapMs, 250);
    EXPECT_LT(longestGapMs, longestThumbMs) << "no longer than one thumbnail's render";
    EXPECT_GT(ticks, 10);

    // The current look is highlighted; a click on another preset's thumbnail applies it.
    ASSERT_FALSE(w.presetName().isEmpty()) << "the phantom opens with a preset";
    EXPECT_EQ(gallery->entry(gallery->currentIndex()).preset.name, w.presetName().toStdString());
    int pick = -1;
    for (int i = 0; i < gallery->count(); ++i)
        if (gallery->entry(i).preset.op != w.currentOperator() && gallery->entry(i).source == "built-in") pick = i;
    ASSERT_GE(pick, 0);
    const Operator before = w.currentOperator();
    const TransferFunction tfBefore = w.userTf();
    const Preset& chosen = gallery->entry(pick).preset;
    QListWidget* list = gallery->list();
    list->scrollToItem(list->item(pick));
    QTest::mouseClick(list->viewport(), Qt::LeftButton, {}, list->visualItemRect(list->item(pick)).center());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(w.currentOperator(), chosen.op);
    EXPECT_EQ(w.lastOutput()->op, chosen.op);
    EXPECT_EQ(w.userTf(), chosen.forDisplay(w.profile())) << "the preset's TF on this display";
    EXPECT_FALSE(w.userTf() == tfBefore);
    EXPECT_EQ(w.presetName().toStdString(), chosen.name);
    EXPECT_EQ(gallery->currentIndex(), pick) << "the applied preset is highlighted";
    w.grab().save(viewer_test::artifactPath("viewer_preset_gallery.png"));
    // As undoable as the menu.
    ASSERT_TRUE(w.canUndoView());
    w.undoView();
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(w.currentOperator(), before);
}

TEST(PresetGallery, ANewDisplayRestartsTheThumbnailsOnIt) {
    QSettings().clear();
    MainWindow w;
    w.resize(1700, 1000);
    w.setRenderSize(96);
    w.show();
    w.openDefaultVolume();
    ASSERT_TRUE(waitForFullRender(w));
    PresetGallery* gallery = w.openPresetGallery();
    ASSERT_TRUE(waitFor([&] { return gallery->renderedCount() >= 1; }, 120000));
    // Mid-pass: the old display's pass is cancelled, every thumbnail is rendered anew on the new one.
    const std::string other = w.profile().name() == "lcd-desktop-300" ? "hdr-projector-2700" : "lcd-desktop-300";
    w.setProfile(QString::fromStdString(other));
    ASSERT_EQ(w.profile().name(), other);
    EXPECT_EQ(gallery->renderedCount(), 0) << "the previous display's thumbnails are not shown as this one's";
    ASSERT_TRUE(waitFor([&] { return !gallery->rendering(); }, 180000));
    for (int i = 0; i < gallery->count(); ++i) {
        ASSERT_TRUE(gallery->rendered(i)) << gallery->entry(i).preset.name;
        EXPECT_EQ(gallery->rendered(i)->profile->name(), other);
    }
}

}  // namespace
