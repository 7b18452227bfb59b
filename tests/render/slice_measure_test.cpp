// Measurements on the slice planes against closed forms: a linear field f(p) = g·p + c sampled at the
// voxel centres of an anisotropic, optionally oblique grid. Trilinear interpolation reproduces a linear
// field exactly, so over a circle of radius r on a plane the mean is f(centre), the SD is |g∥|·r/2
// (g∥ the gradient's in-plane part: the variance of u·e over a uniform disc is r²/4), min and max are
// f(centre) ∓ |g∥|·r, and the area is π·r².
#include "core/error.h"
#include "render/mpr.h"
#include "render/slice_measure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace hdrvr;

namespace {

const Vec3 kGrad{2, 3, -1};  // value units per mm along L, P, S
constexpr double kOffset = 100;

double field(const Vec3& p) { return kGrad[0] * p[0] + kGrad[1] * p[1] + kGrad[2] * p[2] + kOffset; }

// 40 × 30 × 20 voxels of 0.7 × 1.3 × 2.5 mm centred on the origin; `tilt` rotates the grid by
// `tilt` degrees about S then about L (an oblique acquisition).
Volume linearVolume(double tilt_deg = 0) {
    Volume v;
    v.dims = {40, 30, 20};
    v.spacing_mm = {0.7, 1.3, 2.5};
    const double a = tilt_deg * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
    // R = Rx(a)·Rz(a): columns are the grid axes in LPS.
    const Vec3 ax{c, s * c, s * s}, ay{-s, c * c, c * s}, az{0, -s, c};
    v.axis = {ax, ay, az};
    for (int d = 0; d < 3; ++d) {
        v.origin_mm[d] = 0;
        for (int e = 0; e < 3; ++e) v.origin_mm[d] -= v.axis[e][d] * 0.5 * (v.dims[e] - 1) * v.spacing_mm[e];
    }
    v.hu.resize(v.voxelCount());
    for (int k = 0; k < v.dims[2]; ++k)
        for (int j = 0; j < v.dims[1]; ++j)
            for (int i = 0; i < v.dims[0]; ++i) {
                Vec3 p = v.origin_mm;
                for (int d = 0; d < 3; ++d)
                    p[d] += v.axis[0][d] * i * v.spacing_mm[0] + v.axis[1][d] * j * v.spacing_mm[1] +
                            v.axis[2][d] * k * v.spacing_mm[2];
                v.hu[v.index(i, j, k)] = float(field(p));
            }
    v.values_hu = true;
    return v;
}

double inPlaneGradient(SlicePlane plane) {
    const PlaneFrame f = planeFrame(plane);
    double gr = 0, gd = 0;
    for (int d = 0; d < 3; ++d) gr += kGrad[d] * f.right[d], gd += kGrad[d] * f.down[d];
    return std::hypot(gr, gd);
}

TEST(Distance, IsEuclideanInPatientMm) {
    EXPECT_DOUBLE_EQ(distanceMm({0, 0, 0}, {3, 4, 12}), 13.0);
    EXPECT_DOUBLE_EQ(distanceMm({-1, 2, 5}, {-1, 2, 5}), 0.0);
    EXPECT_THROW(distanceMm({0, 0, 0}, {NAN, 0, 0}), InputError);
    EXPECT_THROW(distanceMm({INFINITY, 0, 0}, {0, 0, 0}), InputError);
}

TEST(ValueProbe, InterpolatesTheLinearFieldExactlyAndIsEmptyOutside) {
    for (const double tilt : {0.0, 20.0}) {
        const Volume v = linearVolume(tilt);
        for (const Vec3& p : {Vec3{0, 0, 0}, Vec3{3.3, -4.1, 7.7}, Vec3{-6, 5, -9}}) {
            const auto got = sampleVolume(v, p);
            ASSERT_TRUE(got) << tilt;
            // float voxels: |f| < 200, so 1e-4 relative to the float's precision.
            EXPECT_NEAR(*got, field(p), 1e-3) << tilt << " at " << p[0] << "," << p[1] << "," << p[2];
        }
        EXPECT_FALSE(sampleVolume(v, {0, 0, 200}));
        EXPECT_FALSE(sampleVolume(v, {NAN, 0, 0}));
    }
    Volume padded = linearVolume();
    padded.padding = -5000.0f;
    std::fill(padded.hu.begin(), padded.hu.end(), -5000.0f);
    EXPECT_FALSE(sampleVolume(padded, {0, 0, 0})) << "all neighbours padding";
}

TEST(EllipseRoi, CircleStatisticsMatchTheClosedFormOnAnisotropicAndObliqueGrids) {
    const double r = 6;
    for (const double tilt : {0.0, 20.0})
        for (const SlicePlane plane : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal}) {
            const Volume v = linearVolume(tilt);
            const Vec3 c{1.5, -2, 3};
            const RoiStats s = ellipseRoiStats(v, {plane, c, r, r});
            const double g = inPlaneGradient(plane);
            const std::string what = std::string(toString(plane)) + " tilt " + std::to_string(tilt);
            EXPECT_EQ(s.plane, plane);
            EXPECT_EQ(s.outside, 0u) << what;
            EXPECT_GT(s.samples, 200u) << what;
            // Mean: the grid is symmetric about the centre, so only float rounding remains.
            EXPECT_NEAR(s.mean, field(c), 1e-3) << what;
            // SD: the sampled disc's second moment differs from the continuous one by O(pitch/r).
            EXPECT_NEAR(s.sd, g * r / 2, 0.01 * g * r / 2) << what;
            // Extremes: the nearest grid point to the rim is within one pitch of it.
            EXPECT_NEAR(s.min, field(c) - g * r, g * s.pitch_mm) << what;
            EXPECT_NEAR(s.max, field(c) + g * r, g * s.pitch_mm) << what;
            EXPECT_LE(s.max, field(c) + g * r + 1e-3) << what;
            EXPECT_NEAR(s.area_mm2, std::numbers::pi * r * r, 1e-9) << what;
        }
}

TEST(EllipseRoi, EllipseSemiAxesFollowThePlanesDisplayAxes) {
    // Axial: the gradient's in-plane part is (2 along L = image x, 3 along P = image y). Over an
    // ellipse with semi-axes a (x), b (y) the variance is (gx·a)²/4 + (gy·b)²/4.
    const Volume v = linearVolume();
    const RoiStats s = ellipseRoiStats(v, {SlicePlane::Axial, {0, 0, 0}, 8, 3});
    EXPECT_NEAR(s.sd, std::hypot(2 * 8.0, 3 * 3.0) / 2, 0.01 * std::hypot(16.0, 9.0) / 2);
    EXPECT_NEAR(s.area_mm2, std::numbers::pi * 8 * 3, 1e-9);
}

TEST(EllipseRoi, PartlyOutsideCountsOnlyTheInsideAndAllOutsideIsRefused) {
    const Volume v = linearVolume();
    // The grid's L extent is ±(40·0.7)/2 = ±14 mm: a circle centred on that face is half outside.
    const RoiStats s = ellipseRoiStats(v, {SlicePlane::Axial, {14, 0, 0}, 5, 5});
    EXPECT_GT(s.outside, 0u);
    EXPECT_NEAR(s.area_mm2, std::numbers::pi * 25 / 2, 0.05 * std::numbers::pi * 25 / 2);
    EXPECT_LE(s.max, field({14, 0, 0}) + std::hypot(2.0, 3.0) * 5 + 1e-3);
    EXPECT_THROW(ellipseRoiStats(v, {SlicePlane::Axial, {100, 0, 0}, 5, 5}), InputError);
    EXPECT_THROW(ellipseRoiStats(v, {SlicePlane::Axial, {0, 0, 0}, 0, 5}), InputError);
    EXPECT_THROW(ellipseRoiStats(v, {SlicePlane::Axial, {0, 0, 0}, 5, -1}), InputError);
    EXPECT_THROW(ellipseRoiStats(v, {SlicePlane::Axial, {0, 0, 0}, NAN, 5}), InputError);
    EXPECT_THROW(ellipseRoiStats(v, {SlicePlane::Axial, {0, NAN, 0}, 5, 5}), InputError);
    EXPECT_THROW(ellipseRoiStats(Volume{}, {SlicePlane::Axial, {0, 0, 0}, 5, 5}), InputError);
}

TEST(ReferenceLines, EachViewShowsTheOtherTwoPlanesThroughThePoint) {
    const Volume v = linearVolume();
    const Vec3 at{3, -4, 5};
    for (const SlicePlane plane : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal}) {
        const SliceGeometry g = sliceGeometry(v, plane, at);
        const auto lines = referenceLines(g, at);
        const auto ip = g.imagePoint(at);
        ASSERT_NE(lines[0].plane, lines[1].plane);
        for (const ReferenceLine& l : lines) {
            EXPECT_NE(l.plane, plane);
            // Axial is horizontal in coronal and sagittal; sagittal vertical in axial and coronal;
            // coronal horizontal in axial, vertical in sagittal.
            const bool vertical = l.plane == SlicePlane::Sagittal || (l.plane == SlicePlane::Coronal && plane == SlicePlane::Sagittal);
            EXPECT_EQ(l.vertical, vertical) << toString(plane) << " / " << toString(l.plane);
            EXPECT_DOUBLE_EQ(l.position_px, vertical ? ip[0] : ip[1]);
        }
    }
    const Rgb8 a = planeColour(SlicePlane::Axial), c = planeColour(SlicePlane::Coronal), s = planeColour(SlicePlane::Sagittal);
    EXPECT_GT(a.r, 2 * a.g);                 // red
    EXPECT_GT(c.g, 2 * c.r);                 // green
    EXPECT_GT(s.r, 2 * s.b);                 // yellow
    EXPECT_GT(s.g, 2 * s.b);
}

}  // namespace
