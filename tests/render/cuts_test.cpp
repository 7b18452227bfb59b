// Cuts (render/cuts.h): what checkCuts refuses, the half-spaces of a crop box and a slab, and the ray
// interval they leave, edge rows included (a ray parallel to a plane, a cut that removes everything).
#include "render/cuts.h"

#include "core/error.h"
#include "render/volume_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace hdrvr {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN(), kInf = std::numeric_limits<double>::infinity();

TEST(Cuts, CheckRefusesWhatNoRendererTakesAndNamesIt) {
    struct Row {
        const char* what;
        Cuts cuts;
        const char* inMessage;
    };
    auto clips = [](int n) {
        Cuts c;
        c.clips.assign(size_t(n), HalfSpace{{1, 0, 0}, 0});
        return c;
    };
    const Row rows[] = {
        {"empty crop", Cuts{CropBox{{0, 5, 0}, {1, 4, 1}}, {}, {}}, "y range 5:4 mm is empty"},
        {"NaN crop", Cuts{CropBox{{kNan, 0, 0}, {1, 1, 1}}, {}, {}}, "finite"},
        {"infinite crop", Cuts{CropBox{{0, 0, 0}, {1, kInf, 1}}, {}, {}}, "finite"},
        {"zero normal", Cuts{{}, {HalfSpace{{0, 0, 0}, 1}}, {}}, "non-zero"},
        {"NaN normal", Cuts{{}, {HalfSpace{{kNan, 0, 1}, 1}}, {}}, "finite"},
        {"NaN offset", Cuts{{}, {HalfSpace{{0, 0, 1}, kNan}}, {}}, "offset"},
        {"seven planes", clips(7), "7 clip planes; expected at most 6"},
        {"zero slab", Cuts{{}, {}, Slab{{0, 0, 0}, 0, {}}}, "thickness 0 mm"},
        {"negative slab", Cuts{{}, {}, Slab{{0, 0, 0}, -2, {}}}, "thickness -2 mm"},
        {"infinite slab", Cuts{{}, {}, Slab{{0, 0, 0}, kInf, {}}}, "thickness inf mm"},
        {"NaN slab centre", Cuts{{}, {}, Slab{{0, kNan, 0}, 1, {}}}, "slab centre"},
        {"zero slab normal", Cuts{{}, {}, Slab{{0, 0, 0}, 1, Vec3{0, 0, 0}}}, "slab normal"},
    };
    for (const Row& r : rows) {
        try {
            checkCuts(r.cuts);
            ADD_FAILURE() << r.what << ": accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(r.inMessage), std::string::npos) << r.what << ": " << e.what();
        }
        RenderSettings s;
        s.cuts = r.cuts;
        EXPECT_THROW(checkRenderSettings(s), InputError) << r.what;
    }
    EXPECT_NO_THROW(checkCuts(clips(kMaxClipPlanes)));
    EXPECT_NO_THROW(checkCuts(Cuts{CropBox{{1, 1, 1}, {1, 1, 1}}, {}, Slab{{0, 0, 0}, 1e-3, Vec3{0, 0, 5}}}));
    EXPECT_NO_THROW(checkCuts(Cuts{}));
    EXPECT_TRUE(Cuts{}.empty());
}

TEST(Cuts, HalfSpacesOfACropBoxAClipAndASlab) {
    Cuts c;
    c.crop = CropBox{{-1, -2, -3}, {1, 2, 3}};
    c.clips = {HalfSpace{{0, 0, 2}, 4}};                  // z ≥ 2, normalised
    c.slab = Slab{{0, 0, 10}, 4, std::nullopt};            // the view direction's
    const auto h = cutHalfSpaces(c, {0, 1, 0});
    ASSERT_EQ(h.size(), 6u + 1u + 2u);
    EXPECT_EQ(h[0].normal, (Vec3{1, 0, 0}));
    EXPECT_EQ(h[0].offset, -1);
    EXPECT_EQ(h[1].normal, (Vec3{-1, 0, 0}));
    EXPECT_EQ(h[1].offset, -1);
    EXPECT_EQ(h[6].normal, (Vec3{0, 0, 1}));
    EXPECT_EQ(h[6].offset, 2);
    EXPECT_EQ(h[7].normal, (Vec3{0, 1, 0}));  // y ≥ −2 and −y ≥ −2: |y − 0| ≤ 2
    EXPECT_EQ(h[7].offset, -2);
    EXPECT_EQ(h[8].offset, -2);
    EXPECT_EQ(cutHalfSpaces(Cuts{}, {0, 0, 1}).size(), 0u);
}

TEST(Cuts, RayIntervalIsNarrowedExactlyAtThePlanes) {
    const std::vector<HalfSpace> h = {HalfSpace{{0, 1, 0}, 2.25}, HalfSpace{{0, -1, 0}, -7.5}};  // 2.25 ≤ y ≤ 7.5
    double t0 = 0, t1 = 100;
    bool a = false, b = false;
    ASSERT_TRUE(clipRayInterval(h, {3, -10, 0}, {0, 1, 0}, t0, t1, a, b));
    EXPECT_DOUBLE_EQ(t0, 12.25);
    EXPECT_DOUBLE_EQ(t1, 17.5);
    EXPECT_TRUE(a && b);
    // Planes outside the interval leave it (and say so).
    t0 = 13;
    t1 = 14;
    ASSERT_TRUE(clipRayInterval(h, {3, -10, 0}, {0, 1, 0}, t0, t1, a, b));
    EXPECT_EQ(t0, 13);
    EXPECT_EQ(t1, 14);
    EXPECT_FALSE(a || b);
    // Parallel to the planes: inside keeps all, outside keeps nothing.
    t0 = 0;
    t1 = 5;
    EXPECT_TRUE(clipRayInterval(h, {0, 3, 0}, {1, 0, 0}, t0, t1, a, b));
    EXPECT_EQ(t1, 5);
    EXPECT_FALSE(clipRayInterval(h, {0, 8, 0}, {1, 0, 0}, t0, t1, a, b));
    // Disjoint half-spaces: nothing.
    t0 = 0;
    t1 = 100;
    EXPECT_FALSE(clipRayInterval({HalfSpace{{0, 1, 0}, 5}, HalfSpace{{0, -1, 0}, -4}}, {0, -10, 0}, {0, 1, 0}, t0, t1, a, b));
}

TEST(Cuts, VolumeBoundsEncloseTheVoxelBoxInPatientAxes) {
    Volume v;
    v.dims = {10, 20, 5};
    v.spacing_mm = {1, 0.5, 2};
    v.origin_mm = {100, -50, 7};
    EXPECT_EQ(volumeBounds(v).lo, (Vec3{99.5, -50.25, 6}));
    EXPECT_EQ(volumeBounds(v).hi, (Vec3{109.5, -40.25, 16}));
    // Axes turned 90° about z: i runs along −y, j along +x.
    v.axis = {{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
    EXPECT_EQ(volumeBounds(v).lo, (Vec3{99.75, -59.5, 6}));
    EXPECT_EQ(volumeBounds(v).hi, (Vec3{109.75, -49.5, 16}));
}

}  // namespace
}  // namespace hdrvr
