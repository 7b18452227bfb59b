// The Cuts dock in the real main window: the crop box set through its spin boxes cuts the render (the
// cropped-away part black, the rest still seen) and is drawn on the slice views; clip planes placed at
// a slice view's plane through the crosshair; the slab centred on the crosshair; Reset; a new study
// starts without cuts. A screenshot goes to build/artifacts/viewer_cuts.png.
#include "qt_test_env.h"

#include "app/viewer/main_window.h"
#include "app/viewer/synthetic_head.h"

#include <QCheckBox>
#include <QCoreApplication>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QImage>
#include <QLabel>
#include <QSettings>

#include <gtest/gtest.h>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitForFullRender;

namespace {

std::shared_ptr<const LoadedSeries> smallHead() {
    auto s = std::make_shared<LoadedSeries>();
    s->volume = std::make_shared<Volume>(syntheticHead(48));
    s->label = "synthetic head";
    return s;
}

size_t litPixels(const MainWindow& w) {
    const auto out = w.lastOutput();
    size_t n = 0;
    for (float L : out->result.luminance.data) n += L > float(out->tables.black_cd_m2) * 1.01f;
    return n;
}

// Pixels of the crop box's outline colour (render: slice_view.cpp) in a widget's grab.
int outlinePixels(QWidget* view) {
    const QImage img = view->grab().toImage();
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) n += img.pixel(x, y) == qRgb(230, 80, 230);
    return n;
}

TEST(MainWindowCuts, CropClipAndSlabFromTheCutsDock) {
    QSettings().clear();
    MainWindow w;
    w.resize(1500, 950);
    w.setRenderSize(128);
    w.show();
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_TRUE(w.cuts().empty());
    const size_t whole = litPixels(w);
    ASSERT_GT(whole, 1000u);
    EXPECT_EQ(outlinePixels(w.sliceView(SliceAxis::Axial)), 0);

    // Keep the patient's right half: x from the volume's low bound to its centre.
    auto* crop = w.findChild<QCheckBox*>("cropCheck");
    auto* xHi = w.findChild<QDoubleSpinBox*>("cropxHi");
    auto* xLo = w.findChild<QDoubleSpinBox*>("cropxLo");
    ASSERT_TRUE(crop && xHi && xLo);
    const CropBox bounds = volumeBounds(w.fields()->volume());
    EXPECT_NEAR(xLo->value(), bounds.lo[0], 0.05);  // the box starts at the volume's bounds
    EXPECT_NEAR(xHi->value(), bounds.hi[0], 0.05);
    const double centreX = volumeCentre(w.fields()->volume())[0];
    xHi->setValue(centreX);
    crop->setChecked(true);
    ASSERT_TRUE(waitForFullRender(w));
    ASSERT_TRUE(w.cuts().crop);
    EXPECT_NEAR(w.cuts().crop->hi[0], centreX, 0.05);
    EXPECT_TRUE(w.renderSettings(false).cuts.crop) << "renders take the cuts";
    const size_t half = litPixels(w);
    EXPECT_LT(half, whole * 3 / 4) << "about half of the head is cut away";
    EXPECT_GT(half, whole / 4);
    // The lower end follows an upper end moved below it: never an empty box.
    xHi->setValue(xLo->value() - 10);
    EXPECT_LE(xLo->value(), xHi->value());
    xHi->setValue(centreX);
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_GT(outlinePixels(w.sliceView(SliceAxis::Axial)), 50) << "the crop box's extent on the axial view";
    auto* dock = w.findChild<QDockWidget*>("cutsDock");
    ASSERT_TRUE(dock);
    dock->raise();  // (a tab beside the Measurements dock)
    QCoreApplication::processEvents();
    EXPECT_TRUE(w.grab().save(viewer_test::artifactPath("viewer_cuts.png")));

    // A clip plane at the axial plane through the crosshair (keep superior), then the other side.
    const Vec3 at = w.crosshairPoint();
    w.clipAtSlicePlane(SliceAxis::Axial);
    ASSERT_EQ(w.cuts().clips.size(), 1u);
    EXPECT_EQ(w.cuts().clips[0].normal, (Vec3{0, 0, 1}));
    EXPECT_DOUBLE_EQ(w.cuts().clips[0].offset, at[2]);
    w.clipAtSlicePlane(SliceAxis::Coronal, true);
    ASSERT_EQ(w.cuts().clips.size(), 2u);
    EXPECT_EQ(w.cuts().clips[1].normal, (Vec3{0, -1, 0}));
    EXPECT_DOUBLE_EQ(w.cuts().clips[1].offset, -at[1]);
    for (int i = 0; i < 8; ++i) w.clipAtSlicePlane(SliceAxis::Sagittal);
    EXPECT_EQ(w.cuts().clips.size(), size_t(kMaxClipPlanes)) << "the oldest plane goes beyond the limit";
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_LT(litPixels(w), half);

    // The slab, centred on the crosshair.
    auto* slab = w.findChild<QDoubleSpinBox*>("slabThickness");
    ASSERT_TRUE(slab);
    slab->setValue(12.5);
    ASSERT_TRUE(w.cuts().slab);
    EXPECT_EQ(w.cuts().slab->thickness_mm, 12.5);
    EXPECT_EQ(w.cuts().slab->centre, at);
    EXPECT_FALSE(w.cuts().slab->normal) << "perpendicular to the viewing direction";
    EXPECT_TRUE(w.findChild<QLabel*>("cutsInfo")->text().contains("slab 12.5 mm"));

    // Reset: nothing cut, the whole head again.
    w.resetCuts();
    EXPECT_TRUE(w.cuts().empty());
    EXPECT_FALSE(crop->isChecked());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(litPixels(w), whole);
    EXPECT_EQ(outlinePixels(w.sliceView(SliceAxis::Axial)), 0);

    // A new study starts without cuts.
    w.clipAtSlicePlane(SliceAxis::Axial);
    w.openVolume(smallHead());
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_TRUE(w.cuts().empty());
    w.close();
}

}  // namespace
