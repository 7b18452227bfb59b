#include "render/mpr.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

using namespace hdrvr;

namespace {

// A volume on the grid given by `axis` (rows of direction cosines), sampled from a patient-space
// function f(LPS mm), centred at the origin.
Volume sampled(std::array<int, 3> dims, std::array<double, 3> spacing, std::array<std::array<double, 3>, 3> axis,
               const std::function<float(const Vec3&)>& f) {
    Volume v;
    v.dims = dims;
    v.spacing_mm = spacing;
    v.axis = axis;
    for (int c = 0; c < 3; ++c) {
        v.origin_mm[c] = 0;
        for (int a = 0; a < 3; ++a) v.origin_mm[c] -= axis[a][c] * spacing[a] * (dims[a] - 1) / 2;
    }
    v.hu.resize(v.voxelCount());
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                Vec3 p = v.origin_mm;
                const int ijk[3] = {i, j, k};
                for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c) p[c] += axis[a][c] * spacing[a] * ijk[a];
                v.hu[v.index(i, j, k)] = f(p);
            }
    return v;
}

// Linear in patient space, so trilinear resampling reproduces it exactly wherever it samples.
float linear(const Vec3& p) { return float(1000 + 3 * p[0] + 5 * p[1] + 7 * p[2]); }

TEST(OrientationLabel, LettersOfPatientDirections) {
    struct Row {
        Vec3 d;
        const char* want;
    };
    const double s30 = 0.5, c30 = std::sqrt(3.0) / 2;
    for (const Row& r : {Row{{1, 0, 0}, "L"}, Row{{-1, 0, 0}, "R"}, Row{{0, 1, 0}, "P"}, Row{{0, -1, 0}, "A"},
                         Row{{0, 0, 1}, "S"}, Row{{0, 0, -1}, "I"}, Row{{s30, -c30, 0}, "AL"}, Row{{-c30, 0, -s30}, "RI"},
                         Row{{0.1, -0.995, 0}, "A"},  // 6° off anterior: below the 0.25 letter threshold
                         Row{{0.58, 0.58, -0.58}, "LPI"}, Row{{0, 0, 0}, ""}})
        EXPECT_EQ(orientationLabel(r.d), r.want) << r.d[0] << "," << r.d[1] << "," << r.d[2];
}

TEST(SliceGeometry, RadiologicalAndNeurologicalLabels) {
    const Volume v = sampled({8, 8, 8}, {1, 1, 1}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    auto labels = [&](SlicePlane p, SliceConvention c) {
        SliceOptions o;
        o.convention = c;
        const EdgeLabels l = sliceGeometry(v, p, {0, 0, 0}, o).labels;
        return l.top + l.bottom + l.left + l.right;
    };
    EXPECT_EQ(labels(SlicePlane::Axial, SliceConvention::Radiological), "APRL");
    EXPECT_EQ(labels(SlicePlane::Coronal, SliceConvention::Radiological), "SIRL");
    EXPECT_EQ(labels(SlicePlane::Sagittal, SliceConvention::Radiological), "SIAP");
    EXPECT_EQ(labels(SlicePlane::Axial, SliceConvention::Neurological), "APLR");
    EXPECT_EQ(labels(SlicePlane::Coronal, SliceConvention::Neurological), "SILR");
    EXPECT_EQ(labels(SlicePlane::Sagittal, SliceConvention::Neurological), "SIAP");
}

TEST(SliceGeometry, WholeExtentCentredAtFinestSpacing) {
    // 20 × 10 × 6 voxels of 1 × 2 × 3 mm: 20 × 20 × 18 mm; coronal at the finest spacing (1 mm) is 20 × 18.
    const Volume v = sampled({20, 10, 6}, {1, 2, 3}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    const SliceGeometry g = sliceGeometry(v, SlicePlane::Coronal, {2, 3, 4});
    EXPECT_EQ(g.width, 20);
    EXPECT_EQ(g.height, 18);
    EXPECT_DOUBLE_EQ(g.pixel_mm, 1.0);
    // Centred on the volume in the plane, through the point along the normal (posterior).
    EXPECT_NEAR(g.centre_lps[0], 0, 1e-12);
    EXPECT_NEAR(g.centre_lps[1], 3, 1e-12);
    EXPECT_NEAR(g.centre_lps[2], 0, 1e-12);
    const Vec3 c = g.patientPoint(g.width / 2.0, g.height / 2.0);
    EXPECT_NEAR(c[1], 3, 1e-12);
    // --size: the longer side gets N pixels.
    SliceOptions o;
    o.size = 40;
    const SliceGeometry s = sliceGeometry(v, SlicePlane::Coronal, {0, 0, 0}, o);
    EXPECT_EQ(s.width, 40);
    EXPECT_DOUBLE_EQ(s.pixel_mm, 0.5);
    const auto ip = s.imagePoint(s.patientPoint(7.25, 3.5));
    EXPECT_NEAR(ip[0], 7.25, 1e-9);
    EXPECT_NEAR(ip[1], 3.5, 1e-9);
}

TEST(ResampleSlice, PatientSpaceNotVoxelOrder) {
    // The same patient-space content stored four ways: plain, stacked superior → inferior (k = −z),
    // rows flipped (i = −x, then k = −z for a right-handed frame), and acquired coronal. Every plane
    // must come out the same: the linear field is exact under trilinear interpolation.
    const Volume plain = sampled({9, 9, 9}, {2, 2, 2}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    const Volume ks = sampled({9, 9, 9}, {2, 2, 2}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}}, linear);
    const Volume rows = sampled({9, 9, 9}, {2, 2, 2}, {{{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}}}, linear);
    const Volume coronal = sampled({9, 9, 9}, {2, 2, 2}, {{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}}, linear);
    for (const SlicePlane p : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal}) {
        const SliceImage ref = resampleSlice(plain, sliceGeometry(plain, p, {2, -4, 6}));
        for (const Volume* v : {&ks, &rows, &coronal}) {
            const SliceImage s = resampleSlice(*v, sliceGeometry(*v, p, {2, -4, 6}));
            ASSERT_EQ(s.values.size(), ref.values.size()) << toString(p);
            for (size_t k = 0; k < s.values.size(); ++k) {
                ASSERT_EQ(s.inside[k], ref.inside[k]) << toString(p) << " pixel " << k;
                ASSERT_NEAR(s.values[k], ref.values[k], 1e-3) << toString(p) << " pixel " << k;
            }
        }
        // And the values are the field's at the pixel's patient position (inside the voxel-centre box).
        const SliceGeometry& g = ref.geometry;
        const int ix = g.width / 2, iy = g.height / 2;
        const Vec3 q = g.patientPoint(ix + 0.5, iy + 0.5);
        const size_t k = size_t(iy) * g.width + ix;
        EXPECT_NEAR(ref.values[k], linear(q), 1e-3) << toString(p);
    }
}

TEST(ResampleSlice, ObliqueVolumeFindsAStructureWhereItIs) {
    // A bright ball at (10, −20, 5) mm in a volume rotated 20° about two axes.
    const double a = 20 * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
    // Rz(20°)·Rx(20°) applied to the identity frame.
    const std::array<std::array<double, 3>, 3> axis{{{c, s, 0}, {-s * c, c * c, s}, {s * s, -c * s, c}}};
    const Volume v = sampled({40, 40, 40}, {1.5, 1.5, 1.5}, axis, [](const Vec3& p) {
        return std::hypot(p[0] - 10, p[1] + 20, p[2] - 5) < 4 ? 2000.0f : 0.0f;
    });
    const Vec3 ball{10, -20, 5};
    for (const SlicePlane p : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal}) {
        const SliceImage img = resampleSlice(v, sliceGeometry(v, p, ball));
        double sx = 0, sy = 0, n = 0;
        for (int y = 0; y < img.geometry.height; ++y)
            for (int x = 0; x < img.geometry.width; ++x)
                if (img.values[size_t(y) * img.geometry.width + x] > 1000) sx += x + 0.5, sy += y + 0.5, ++n;
        ASSERT_GT(n, 10) << toString(p);
        const auto want = img.geometry.imagePoint(ball);
        // Within one voxel (1.5 mm = 1 pixel at the finest spacing).
        EXPECT_NEAR(sx / n, want[0], 1.0) << toString(p);
        EXPECT_NEAR(sy / n, want[1], 1.0) << toString(p);
    }
}

TEST(ResampleSlice, OutsideAndPaddingAreNotInside) {
    Volume v = sampled({4, 4, 4}, {1, 1, 1}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    v.padding = -3000.0f;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) v.hu[v.index(i, j, 3)] = -3000.0f;
    // The axial plane through the padded top slice: nothing inside.
    const SliceImage top = resampleSlice(v, sliceGeometry(v, SlicePlane::Axial, {0, 0, 1.5}));
    for (auto in : top.inside) EXPECT_EQ(in, 0);
    const SliceImage mid = resampleSlice(v, sliceGeometry(v, SlicePlane::Axial, {0, 0, 0.5}));
    for (auto in : mid.inside) EXPECT_EQ(in, 1);
}

TEST(WindowSlice, GreyLevelsAndUnits) {
    SliceImage s;
    s.values = {0, 200, 400, 320, 1e6f, -50};
    s.inside = {1, 1, 1, 1, 1, 0};
    const auto g = windowSlice(s, {400, 200});
    EXPECT_EQ(g[0], 0);
    EXPECT_EQ(g[1], 127);  // 127.5 truncated
    EXPECT_EQ(g[2], 255);
    EXPECT_EQ(g[3], 255 * 320 / 400);
    EXPECT_EQ(g[4], 255);
    EXPECT_EQ(g[5], 0);  // outside the volume: black
    Volume raw = sampled({3, 3, 3}, {1, 1, 1}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    EXPECT_STREQ(sliceValueUnit(raw), "stored units");
    const SliceWindow wr = defaultSliceWindow(raw);  // the data range: 1000 ± 15 mm·(3 + 5 + 7)/mm
    EXPECT_NEAR(wr.window, 30, 1e-3);
    EXPECT_NEAR(wr.level, 1000, 1e-3);
    raw.values_hu = true;
    EXPECT_STREQ(sliceValueUnit(raw), "HU");
    EXPECT_EQ(defaultSliceWindow(raw).window, 400);
}

TEST(SliceStack, OneSlicePerVoxelAndBack) {
    const Volume v = sampled({10, 12, 7}, {1, 1, 2.5}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}}, linear);
    EXPECT_EQ(sliceStack(v, SlicePlane::Axial).count, 7);
    EXPECT_EQ(sliceStack(v, SlicePlane::Coronal).count, 12);
    EXPECT_EQ(sliceStack(v, SlicePlane::Sagittal).count, 10);
    for (int i = 0; i < 7; ++i) {
        const Vec3 p = slicePoint(v, SlicePlane::Axial, i, {1, 2, 3});
        EXPECT_NEAR(p[2], (i - 3) * 2.5, 1e-9);  // index grows towards superior, whatever k does
        EXPECT_EQ(sliceIndexAt(v, SlicePlane::Axial, p), i);
    }
    EXPECT_EQ(sliceIndexAt(v, SlicePlane::Axial, {0, 0, 1e9}), 6);
}

TEST(LabelSlice, LettersInTheMarginImageUntouched) {
    const Volume v = sampled({60, 60, 60}, {1, 1, 1}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    const SliceGeometry g = sliceGeometry(v, SlicePlane::Axial, {0, 0, 0});
    std::vector<std::uint8_t> grey(size_t(g.width) * g.height, 100);
    const LabelledSlice l = labelSlice(grey, g);
    ASSERT_GT(l.margin_x, 0);
    ASSERT_GT(l.margin_y, 0);
    EXPECT_EQ(l.width, g.width + 2 * l.margin_x);
    auto px = [&](int x, int y) { return &l.rgb[(size_t(y) * l.width + x) * 3]; };
    // No overlay inside the image.
    for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
            const auto* p = px(x + l.margin_x, y + l.margin_y);
            ASSERT_TRUE(p[0] == 100 && p[1] == 100 && p[2] == 100) << x << "," << y;
        }
    // A letter in each margin (yellow pixels).
    auto yellowIn = [&](int x0, int y0, int x1, int y1) {
        int n = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) n += px(x, y)[0] == 255 && px(x, y)[2] == 64;
        return n;
    };
    EXPECT_GT(yellowIn(0, 0, l.width, l.margin_y), 0);                              // top: A
    EXPECT_GT(yellowIn(0, l.height - l.margin_y, l.width, l.height), 0);            // bottom: P
    EXPECT_GT(yellowIn(0, l.margin_y, l.margin_x, l.height - l.margin_y), 0);       // left: R
    EXPECT_GT(yellowIn(l.width - l.margin_x, l.margin_y, l.width, l.height - l.margin_y), 0);  // right: L
    // With the crosshair, the other planes' reference lines: in the axial view the coronal plane is
    // the point's row (green), the sagittal plane its column (yellow).
    const LabelledSlice c = labelSlice(grey, g, true, {0, 0, 0});
    const auto ip = g.imagePoint({0, 0, 0});
    const auto* q = &c.rgb[(size_t(int(ip[1]) + c.margin_y) * c.width + c.margin_x + 3) * 3];
    const Rgb8 green = planeColour(SlicePlane::Coronal), yellow = planeColour(SlicePlane::Sagittal);
    EXPECT_TRUE(q[0] == green.r && q[1] == green.g && q[2] == green.b);
    const auto* col = &c.rgb[(size_t(c.margin_y + 3) * c.width + c.margin_x + int(ip[0])) * 3];
    EXPECT_TRUE(col[0] == yellow.r && col[1] == yellow.g && col[2] == yellow.b);
}

TEST(OrientationMarker, FollowsTheCamera) {
    auto find = [](const std::array<MarkerAxis, 6>& m, char c) {
        for (const auto& a : m)
            if (a.letter == c) return a;
        return MarkerAxis{};
    };
    Camera cam;  // azimuth 0, elevation 0: the anterior view
    auto m = orientationMarker(cam);
    EXPECT_NEAR(find(m, 'L').x, 1, 1e-9);   // the patient's left on the viewer's right
    EXPECT_NEAR(find(m, 'S').y, -1, 1e-9);  // superior up
    EXPECT_NEAR(find(m, 'A').depth, 1, 1e-9);  // anterior towards the viewer
    cam.azimuth_deg = 90;  // the viewer moves to the patient's left: anterior on the viewer's left
    m = orientationMarker(cam);
    EXPECT_NEAR(find(m, 'A').x, -1, 1e-9);
    EXPECT_NEAR(find(m, 'L').depth, 1, 1e-9);
    cam.azimuth_deg = 0;
    cam.elevation_deg = 89;  // from above: anterior points down the screen
    m = orientationMarker(cam);
    EXPECT_GT(find(m, 'A').y, 0.99);
}

TEST(SliceGeometry, BadInputThrows) {
    const Volume v = sampled({4, 4, 4}, {1, 1, 1}, {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, linear);
    EXPECT_THROW(sliceGeometry(Volume{}, SlicePlane::Axial, {0, 0, 0}), InputError);
    EXPECT_THROW(sliceGeometry(v, SlicePlane::Axial, {std::nan(""), 0, 0}), InputError);
    SliceOptions o;
    o.size = -1;
    EXPECT_THROW(sliceGeometry(v, SlicePlane::Axial, {0, 0, 0}, o), InputError);
}

}  // namespace
