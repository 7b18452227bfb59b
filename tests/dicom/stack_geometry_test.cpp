// Grouping and stack geometry on synthetic headers (no files): splits, duplicates, tilt, gaps.
#include "dicom/series_scanner.h"
#include "dicom/stack_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrvr::dicom {
namespace {

FrameHeader frame(const std::string& sop, double z, double y = 0) {
    FrameHeader f;
    f.path = sop + ".dcm";
    f.sopInstanceUid = sop;
    f.seriesUid = "1.2.3";
    f.modality = "CT";
    f.imageType = "ORIGINAL\\PRIMARY\\AXIAL";
    f.rows = f.columns = 4;
    f.bitsAllocated = f.bitsStored = 16;
    f.highBit = 15;
    f.position = std::array<double, 3>{0, y, z};
    f.orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
    f.pixelSpacing = std::array<double, 2>{0.5, 0.5};
    f.hasPixelData = true;
    return f;
}

TEST(StackGeometry, SortsByPositionOnTheNormalNotByInstanceNumber) {
    std::vector<FrameHeader> v{frame("c", 4), frame("a", 0), frame("b", 2)};
    v[0].instanceNumber = 1;
    const auto g = sortAndMeasureStack(v);
    EXPECT_EQ(v[0].sopInstanceUid, "a");
    EXPECT_EQ(v[2].sopInstanceUid, "c");
    EXPECT_DOUBLE_EQ(g.sliceSpacing, 2);
    EXPECT_TRUE(g.uniform);
    EXPECT_FALSE(g.tilted);
}

TEST(StackGeometry, TiltAngleFromShearedPositions) {
    // Each slice shifted 1 mm along +y per 2 mm in z: atan(1/2) = 26.565°.
    std::vector<FrameHeader> v;
    for (int k = 0; k < 5; ++k) v.push_back(frame("s" + std::to_string(k), 2.0 * k, 1.0 * k));
    const auto g = sortAndMeasureStack(v);
    EXPECT_TRUE(g.tilted);
    EXPECT_NEAR(g.tiltDeg, std::atan(0.5) * 180 / M_PI, 1e-9);
    EXPECT_DOUBLE_EQ(g.sliceSpacing, 2);  // measured on the normal, not along the shear
}

TEST(StackGeometry, MissingSlicesCountedInGaps) {
    std::vector<FrameHeader> v{frame("a", 0), frame("b", 1), frame("c", 2), frame("d", 5), frame("e", 6)};
    const auto g = sortAndMeasureStack(v);
    EXPECT_FALSE(g.uniform);
    EXPECT_EQ(g.missingSlices, 2);
    ASSERT_EQ(g.gapNotes.size(), 1u);
    EXPECT_NE(g.gapNotes[0].find("between slices 3 and 4"), std::string::npos) << g.gapNotes[0];
}

TEST(GroupSeries, TemporalPositionsSplitRepeatedStacks) {
    std::vector<FrameHeader> v;
    for (int t = 1; t <= 2; ++t)
        for (int k = 0; k < 3; ++k) {
            auto f = frame("t" + std::to_string(t) + "k" + std::to_string(k), 2.0 * k);
            f.temporalPosition = t;
            v.push_back(f);
        }
    const auto r = groupSeries(v);
    ASSERT_EQ(r.series.size(), 2u);
    EXPECT_EQ(r.series[0].slices, 3);
    EXPECT_EQ(r.series[0].splitReason, "temporal position 1");
    EXPECT_EQ(r.series[1].stack, 2);
}

TEST(GroupSeries, SizeOrientationAndLocalizerSplit) {
    std::vector<FrameHeader> v{frame("a", 0), frame("b", 2), frame("c", 4)};
    auto big = frame("d", 6);
    big.rows = 8;
    auto loc = frame("e", 8);
    loc.imageType = "ORIGINAL\\PRIMARY\\LOCALIZER";
    auto sag = frame("f", 10);
    sag.orientation = std::array<double, 6>{0, 1, 0, 0, 0, -1};
    v.push_back(big);
    v.push_back(loc);
    v.push_back(sag);
    const auto r = groupSeries(v);
    ASSERT_EQ(r.series.size(), 4u);
    EXPECT_EQ(r.series[0].slices, 3);
    int localizers = 0;
    for (const auto& s : r.series) localizers += s.kind == "localizer";
    EXPECT_EQ(localizers, 1);
}

TEST(GroupSeries, DuplicateSopInstanceIsDroppedNotStacked) {
    std::vector<FrameHeader> v{frame("a", 0), frame("b", 2), frame("a", 0)};
    v[2].path = "copy-of-a.dcm";
    const auto r = groupSeries(v);
    ASSERT_EQ(r.series.size(), 1u);
    EXPECT_EQ(r.series[0].slices, 2);
    EXPECT_EQ(r.duplicateInstances, 1);
}

}  // namespace
}  // namespace hdrvr::dicom
