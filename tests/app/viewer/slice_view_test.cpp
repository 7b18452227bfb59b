#include "qt_test_env.h"

#include "app/viewer/slice_view.h"

#include <gtest/gtest.h>

using namespace hdrvr;
using namespace hdrvr::viewer;

namespace {

// 4 × 3 × 5 voxels of 1 × 2 × 3 mm, value 100·i + 10·j + k; `down` stores the slices superior →
// inferior (k = −z) with the same patient-space content.
Volume ramp(bool down = false) {
    Volume v;
    v.dims = {4, 3, 5};
    v.spacing_mm = {1, 2, 3};
    if (down) {
        v.axis[2] = {0, 0, -1};
        v.origin_mm = {0, 0, 12};
    }
    v.hu.resize(v.voxelCount());
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 4; ++i) v.hu[v.index(i, j, k)] = float(100 * i + 10 * j + (down ? 4 - k : k));
    return v;
}

TEST(SliceImage, WindowLevelMapsValuesToGreyAtSquarePixels) {
    const Volume v = ramp();
    // W 400, L 200: 0 → 0, 200 → 127, 400 and above → 255. Pixels at the finest spacing (1 mm):
    // the axial plane is 4 × 6 pixels (4 mm × 6 mm).
    const QImage img = sliceImage(v, SliceAxis::Axial, 0, {400, 200});
    ASSERT_EQ(img.width(), 4);
    ASSERT_EQ(img.height(), 6);
    EXPECT_EQ(qGray(img.pixel(0, 0)), 0);           // i 0, j 0, k 0
    EXPECT_EQ(qGray(img.pixel(2, 0)), 127);         // 200: 127.5 truncated
    EXPECT_EQ(qGray(img.pixel(3, 5)), 255 * 320 / 400);  // i 3, j 2
}

TEST(SliceImage, CoronalAndSagittalAreSuperiorUpWhateverTheStacking) {
    for (bool down : {false, true}) {
        const Volume v = ramp(down);
        SliceGeometry g;
        const QImage sag = sliceImage(v, SliceAxis::Sagittal, 2, {1000, 500}, SliceConvention::Radiological, &g);
        ASSERT_EQ(sag.height(), 15);  // 5 slices × 3 mm
        EXPECT_EQ(g.labels.top, "S");
        // The top row is the most superior slice (k 4 when stacked upwards): a higher value.
        EXPECT_GT(qGray(sag.pixel(1, 0)), qGray(sag.pixel(1, 14))) << down;
        EXPECT_EQ(sliceImage(v, SliceAxis::Coronal, 1, {1000, 500}), sliceImage(ramp(!down), SliceAxis::Coronal, 1, {1000, 500}));
    }
    EXPECT_EQ(sliceCount(ramp(), SliceAxis::Sagittal), 4);
    EXPECT_EQ(sliceCount(ramp(), SliceAxis::Axial), 5);
}

TEST(SliceImage, OutOfRangeIndicesClamp) {
    const Volume v = ramp();
    EXPECT_EQ(sliceImage(v, SliceAxis::Axial, 99, {400, 200}), sliceImage(v, SliceAxis::Axial, 4, {400, 200}));
    EXPECT_EQ(sliceImage(v, SliceAxis::Axial, -5, {400, 200}), sliceImage(v, SliceAxis::Axial, 0, {400, 200}));
}

TEST(SliceView, LabelsUnitsAndStale) {
    auto v = std::make_shared<Volume>(ramp());
    SliceView view(SliceAxis::Axial);
    view.resize(300, 300);
    view.setVolume(v);
    EXPECT_EQ(view.labels().top, "A");
    EXPECT_EQ(view.labels().left, "R");
    EXPECT_EQ(view.valueUnit(), "stored units");
    view.setConvention(SliceConvention::Neurological);
    EXPECT_EQ(view.labels().left, "L");
    auto hu = std::make_shared<Volume>(ramp());
    hu->values_hu = true;
    view.setVolume(hu);
    EXPECT_EQ(view.valueUnit(), "HU");
    view.setStale("Loading…");
    EXPECT_TRUE(view.stale());
    EXPECT_TRUE(view.image().isNull());
    EXPECT_TRUE(view.labels().top.empty());
}

}  // namespace
