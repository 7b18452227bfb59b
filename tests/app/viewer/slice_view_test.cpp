#include "qt_test_env.h"

#include "app/viewer/slice_view.h"

#include <gtest/gtest.h>

using namespace hdrvr;
using namespace hdrvr::viewer;

namespace {

Volume ramp() {
    Volume v;
    v.dims = {4, 3, 5};
    v.spacing_mm = {1, 2, 3};
    v.hu.resize(v.voxelCount());
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 4; ++i) v.hu[v.index(i, j, k)] = float(100 * i + 10 * j + k);
    return v;
}

TEST(SliceImage, WindowLevelMapsHuToGrey) {
    const Volume v = ramp();
    // W 400, L 200: 0 HU → 0, 200 HU → 127.5, 400 HU and above → 255.
    const QImage img = sliceImage(v, SliceAxis::Axial, 0, {400, 200});
    ASSERT_EQ(img.width(), 4);
    ASSERT_EQ(img.height(), 3);
    EXPECT_EQ(qGray(img.pixel(0, 0)), 0);
    EXPECT_EQ(qGray(img.pixel(2, 0)), 127);  // 200 HU: 127.5 truncated
    EXPECT_EQ(qGray(img.pixel(3, 2)), 255 * 320 / 400);
}

TEST(SliceImage, CoronalAndSagittalPutTheLastSliceOnTop) {
    const Volume v = ramp();
    const QImage cor = sliceImage(v, SliceAxis::Coronal, 1, {1000, 500});
    ASSERT_EQ(cor.width(), 4);
    ASSERT_EQ(cor.height(), 5);
    const QImage sag = sliceImage(v, SliceAxis::Sagittal, 2, {1000, 500});
    ASSERT_EQ(sag.width(), 3);
    ASSERT_EQ(sag.height(), 5);
    // Top row = k 4, bottom row = k 0: HU 210+4 vs 210+0 at (i 2, j 1).
    EXPECT_GT(qGray(sag.pixel(1, 0)), qGray(sag.pixel(1, 4)) - 1);
    EXPECT_EQ(sliceCount(v, SliceAxis::Sagittal), 4);
    EXPECT_EQ(slicePixelMm(v, SliceAxis::Coronal), (std::pair<double, double>{1, 3}));
}

TEST(SliceImage, OutOfRangeIndicesClamp) {
    const Volume v = ramp();
    EXPECT_EQ(sliceImage(v, SliceAxis::Axial, 99, {400, 200}), sliceImage(v, SliceAxis::Axial, 4, {400, 200}));
    EXPECT_EQ(sliceImage(v, SliceAxis::Axial, -5, {400, 200}), sliceImage(v, SliceAxis::Axial, 0, {400, 200}));
}

}  // namespace
