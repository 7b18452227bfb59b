// The CPU ray caster with cuts (render/cuts.h) against closed forms: a crop box and a clip plane at
// non-integer voxel positions give the exact partial-cell integral of a constant cube (sum) and the
// value at the cut of a ramp (max); a thick slab gives the closed-form chord T / |d·f| (orthographic
// and perspective); cropping away half of a volume leaves that half black and the other half
// bit-identical. Every march (plain, split at cells, pre-integrated, empty-space skipping) is run.
#include "hdr/perception/jnd_error.h"
#include "render/analytic_scenes.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/image_compare.h"
#include "support/jnd_expect.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace hdrvr {
namespace {

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The length of ray r inside the axis-aligned box [lo, hi] (mm; 0 when it misses).
double boxChord(const Ray& r, const Vec3& lo, const Vec3& hi) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d) {
        if (r.dir[d] == 0) {
            if (r.origin[d] < lo[d] || r.origin[d] > hi[d]) return 0;
            continue;
        }
        double a = (lo[d] - r.origin[d]) / r.dir[d], b = (hi[d] - r.origin[d]) / r.dir[d];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
    }
    return std::max(0.0, t1 - t0);
}

// The voxel box of a volume with identity axes, mm.
void voxelBox(const Volume& v, Vec3& lo, Vec3& hi) {
    for (int d = 0; d < 3; ++d) {
        lo[d] = v.origin_mm[d] - 0.5 * v.spacing_mm[d];
        hi[d] = lo[d] + v.dims[d] * v.spacing_mm[d];
    }
}

struct March {
    bool preint, split, skip;
    std::string name() const {
        return std::string(preint ? "preint" : "plain") + (split ? " split" : "") + (skip ? " skip" : "");
    }
    RenderSettings settings() const {
        RenderSettings s;
        s.preintegrate = preint;
        s.split_at_cells = split;
        s.empty_space_skipping = skip;
        s.step_voxels = 0.37;  // no divisor of any chord
        return s;
    }
};
std::vector<March> marches() {
    std::vector<March> m;
    for (bool preint : {false, true})
        for (bool split : {false, true})
            for (bool skip : {false, true}) m.push_back({preint, split, skip});
    return m;
}

// The closed-form image of a constant cube (sum or max, the scene's TF) whose kept chord per pixel is
// `chord(ray)`; pixels with a chord under 1e-6 mm are black.
template <class Chord>
Image expectedImage(const AnalyticScene& s, const RenderTables& t, Chord chord) {
    const CameraRig rig(s.camera, *s.volume);
    Image e(s.camera.width, s.camera.height, 1, float(t.black_cd_m2));
    for (int y = 0; y < e.height; ++y)
        for (int x = 0; x < e.width; ++x) {
            const double c = chord(rig.ray(x + 0.5, y + 0.5));
            if (!(c > 1e-6)) continue;
            e.data[size_t(y) * e.width + x] = float(t.kind == OperatorKind::Sum
                                                        ? t.black_cd_m2 + t.quantity.y.front() * c / t.reference_mm
                                                        : t.luminanceAtLevel(t.level_tf(100.0)));
        }
    return e;
}

TEST(CpuRaycasterCuts, CropAndClipAtNonIntegerVoxelPositionsGiveTheExactPartialCellIntegral) {
    // Constant cube of 12 voxels (1 mm, centres 0 … 11), oblique view. The crop box and the clip plane
    // cut it at 2.3, 8.6, 7.45, 1.7 mm and along x + y = 12.8: no voxel boundary (±0.5) and no centre.
    // Tolerance 1e-3 JND max (float rounding, as the uncut cube). A cut at voxel granularity (the
    // faces moved to the nearest voxel boundary) is off by more than 1 JND: checked below, so this
    // test would fail a voxel mask.
    const auto p = test::profile();
    CropBox crop{{2.3, -100, 1.7}, {8.6, 7.45, 100}};
    CropBox voxelCrop{{2.5, -100, 1.5}, {8.5, 7.5, 100}};
    const HalfSpace clip{{-1, -1, 0}, -12.8};  // keep x + y ≤ 12.8
    for (Operator op : {Operator::SumValue, Operator::MaxValue}) {
        auto s = constantCubeScene(p, op, 300.0, 12, 40);
        DerivedFields fields(s.volume);
        const RenderTables t = bind(s.tf, p, s.op, fields, s.bind);
        Vec3 lo, hi;
        voxelBox(*s.volume, lo, hi);
        auto keptBox = [&](const CropBox& c) {
            Vec3 a, b;
            for (int d = 0; d < 3; ++d) {
                a[d] = std::max(lo[d], c.lo[d]);
                b[d] = std::min(hi[d], c.hi[d]);
            }
            return std::pair{a, b};
        };
        // Pairs, not structured bindings: clang 14 (the sanitizer build) cannot capture those.
        const std::pair<Vec3, Vec3> kept = keptBox(crop), voxelKept = keptBox(voxelCrop);
        const Image exact = expectedImage(s, t, [&](const Ray& r) { return boxChord(r, kept.first, kept.second); });
        const Image voxel = expectedImage(s, t, [&](const Ray& r) { return boxChord(r, voxelKept.first, voxelKept.second); });
        if (op == Operator::SumValue) {
            EXPECT_GT(compareInJnd(voxel, exact).max, 1.0) << "the test must tell a voxel mask";
        }
        // The clip plane: the cube's chord ∩ {x + y ≤ 12.8}, both convex: the segment of the box chord
        // on the kept side of the plane.
        auto clipChord = [&](const Ray& r) {
            double t0 = 0, t1 = std::numeric_limits<double>::infinity();
            for (int d = 0; d < 3; ++d) {
                if (r.dir[d] == 0) continue;
                double a = (lo[d] - r.origin[d]) / r.dir[d], b = (hi[d] - r.origin[d]) / r.dir[d];
                if (a > b) std::swap(a, b);
                t0 = std::max(t0, a);
                t1 = std::min(t1, b);
            }
            const double sd = r.dir[0] + r.dir[1], so = r.origin[0] + r.origin[1];  // x + y along the ray
            const double tc = (12.8 - so) / sd;
            if (sd > 0) t1 = std::min(t1, tc);
            else t0 = std::max(t0, tc);
            return std::max(0.0, t1 - t0);
        };
        const Image clipped = expectedImage(s, t, clipChord);
        CpuRaycaster rc;
        for (const March& m : marches()) {
            RenderSettings rs = m.settings();
            rs.cuts.crop = crop;
            const auto a = rc.render(fields, t, s.camera, rs);
            EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(a.luminance, exact), 1e-3) << toString(op) << " crop " << m.name();
            rs.cuts = {};
            rs.cuts.clips = {clip};
            const auto b = rc.render(fields, t, s.camera, rs);
            EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(b.luminance, clipped), 1e-3) << toString(op) << " clip " << m.name();
        }
    }
}

TEST(CpuRaycasterCuts, MaxOfARampCutMidCellIsTheValueAtTheCut) {
    // Value 100 + 10·j along y (the view axis: azimuth 0 looks along +y), trilinear exact on it. A cut
    // at y = 5.3 keeps [.., 5.3] (the maximum at the segment's far end, 153) or [5.3, ..] of the
    // reversed ramp (at its near end, 157): the kept segment is closed, so its maximum is the value at
    // the cut, which neither a voxel mask (150) nor midpoint samples (5.3 − h/2) reach. Tolerance
    // 1e-3 value units (float rounding).
    const auto p = test::profile();
    for (bool reversed : {false, true}) {
        auto s = constantCubeScene(p, Operator::MaxValue, 300.0, 12, 32);
        for (int k = 0; k < 12; ++k)
            for (int j = 0; j < 12; ++j)
                for (int i = 0; i < 12; ++i) s.volume->hu[s.volume->index(i, j, k)] = float(100 + 10 * (reversed ? 11 - j : j));
        s.camera.azimuth_deg = 0;
        s.camera.elevation_deg = 0;
        DerivedFields fields(s.volume);
        const RenderTables t = bind(s.tf, p, s.op, fields, s.bind);
        CpuRaycaster rc;
        const float expected = reversed ? 157.0f : 153.0f;
        for (const March& m : marches()) {
            for (bool useCrop : {false, true}) {
                RenderSettings rs = m.settings();
                if (useCrop) rs.cuts.crop = reversed ? CropBox{{-100, 5.3, -100}, {100, 100, 100}} : CropBox{{-100, -100, -100}, {100, 5.3, 100}};
                else rs.cuts.clips = {reversed ? HalfSpace{{0, 1, 0}, 5.3} : HalfSpace{{0, -1, 0}, -5.3}};
                const auto r = rc.render(fields, t, s.camera, rs);
                size_t hits = 0;
                for (size_t i = 0; i < r.hit.size(); ++i) {
                    if (!r.hit[i]) continue;
                    ++hits;
                    ASSERT_NEAR(r.projected.data[i], expected, 1e-3) << "pixel " << i << " " << m.name() << (useCrop ? " crop" : " clip")
                                                                     << (reversed ? " reversed" : "");
                }
                EXPECT_GT(hits, 100u) << m.name();
            }
        }
    }
}

TEST(CpuRaycasterCuts, SlabOfAConstantCubeGivesTheClosedForm) {
    // A slab of 4.3 mm perpendicular to the viewing direction f, centred off the cube's centre by
    // (0.37, −0.21, 0.13) mm: every ray d whose two slab-plane points lie inside the cube keeps the
    // chord T / |d·f| (1/cos of the angle to the axis in perspective); other pixels are not compared.
    // Sum against that, max against the TF's level. Tolerance 1e-3 JND max.
    const auto p = test::profile();
    const double T = 4.3;
    for (Operator op : {Operator::SumValue, Operator::MaxValue}) {
        for (auto proj : {Camera::Projection::Orthographic, Camera::Projection::Perspective}) {
            auto s = constantCubeScene(p, op, 300.0, 16, 40);
            s.camera.projection = proj;
            DerivedFields fields(s.volume);
            const RenderTables t = bind(s.tf, p, s.op, fields, s.bind);
            const Vec3 centre{7.5 + 0.37, 7.5 - 0.21, 7.5 + 0.13};
            const CameraRig rig(s.camera, *s.volume);
            const Vec3 f = rig.forward();
            Vec3 lo, hi;
            voxelBox(*s.volume, lo, hi);
            std::vector<std::uint8_t> mask(size_t(s.camera.width) * s.camera.height, 0);
            const Image expected = expectedImage(s, t, [&](const Ray& r) {
                const double df = dot3(r.dir, f), of = dot3(r.origin, f), cf = dot3(centre, f);
                bool inside = true;
                for (double side : {-0.5, 0.5}) {
                    const double tt = (cf + side * T - of) / df;
                    for (int d = 0; d < 3; ++d) {
                        const double x = r.origin[d] + tt * r.dir[d];
                        inside = inside && x > lo[d] + 1e-6 && x < hi[d] - 1e-6;
                    }
                }
                return inside ? T / std::abs(df) : 0.0;
            });
            size_t compared = 0;
            for (int y = 0; y < s.camera.height; ++y)
                for (int x = 0; x < s.camera.width; ++x)
                    if (expected.data[size_t(y) * s.camera.width + x] > float(t.black_cd_m2)) {
                        mask[size_t(y) * s.camera.width + x] = 1;
                        ++compared;
                    }
            ASSERT_GT(compared, 200u);
            CpuRaycaster rc;
            for (const March& m : marches()) {
                RenderSettings rs = m.settings();
                rs.cuts.slab = Slab{centre, T, std::nullopt};
                const auto r = rc.render(fields, t, s.camera, rs);
                EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(r.luminance, expected, &mask), 1e-3)
                    << toString(op) << (proj == Camera::Projection::Perspective ? " perspective " : " orthographic ") << m.name();
                // The same slab given its normal explicitly.
                rs.cuts.slab->normal = Vec3{2 * f[0], 2 * f[1], 2 * f[2]};
                const auto r2 = rc.render(fields, t, s.camera, rs);
                EXPECT_EQ(r2.luminance.data, r.luminance.data) << m.name();
            }
        }
    }
}

TEST(CpuRaycasterCuts, CroppingAwayHalfTheVolumeLeavesExactlyThatHalfBlack) {
    // The sphere scene seen along +y (azimuth 0: the patient's left, +x, on the image's right). Keep
    // x ≥ 9.3 mm (not on a pixel's ray): every pixel whose ray lies at x < 9.3 is exactly black, every
    // other one bit-identical to the uncropped render (its ray never crosses a cut plane; the other
    // faces of the crop box lie outside the volume). DVR, sum and max, every march.
    const auto p = test::profile();
    auto s = sphereScene(p, 8.0, 24, 48);
    s.camera.azimuth_deg = 0;
    s.camera.elevation_deg = 0;
    DerivedFields fields(s.volume);
    const CameraRig rig(s.camera, *s.volume);
    CpuRaycaster rc;
    for (Operator op : {Operator::Dvr, Operator::SumValue, Operator::MaxValue}) {
        const RenderTables t = bind(s.tf, p, op, fields, s.bind);
        for (const March& m : marches()) {
            RenderSettings rs = m.settings();
            const auto whole = rc.render(fields, t, s.camera, rs);
            rs.cuts.crop = CropBox{{9.3, -1e3, -1e3}, {1e3, 1e3, 1e3}};
            const auto cut = rc.render(fields, t, s.camera, rs);
            size_t blackened = 0, kept = 0;
            for (int y = 0; y < s.camera.height; ++y)
                for (int x = 0; x < s.camera.width; ++x) {
                    const size_t i = size_t(y) * s.camera.width + x;
                    if (rig.ray(x + 0.5, y + 0.5).origin[0] < 9.3) {
                        ASSERT_EQ(cut.luminance.data[i], float(t.black_cd_m2)) << toString(op) << " " << m.name() << " x " << x << " y " << y;
                        blackened += whole.luminance.data[i] > float(t.black_cd_m2);
                    } else {
                        ASSERT_EQ(cut.luminance.data[i], whole.luminance.data[i]) << toString(op) << " " << m.name() << " x " << x << " y " << y;
                        kept += whole.luminance.data[i] > float(t.black_cd_m2);
                    }
                }
            EXPECT_GT(blackened, 100u) << toString(op) << " " << m.name();
            EXPECT_GT(kept, 100u) << toString(op) << " " << m.name();
        }
    }
}

}  // namespace
}  // namespace hdrvr
