// The CPU ray caster's marching paths on the real CT head: each shortcut gives the image of the plain
// march. Empty-space skipping (macro-cell DDA, distance-field jumps, the max operator's coarse blocks
// and neighbour guess), the tight loop for uniform steps, and DVR by optical depth alone (no chroma,
// shading or context) against the transmittance product the rich path keeps.
#include "hdr/perception/jnd_error.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/image_compare.h"
#include "render/io/raw_volume.h"
#include "support/jnd_expect.h"
#include "support/render_scenes.h"
#include "support/stanford_head.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace hdrvr {
namespace {

const std::filesystem::path& kHead = test::kStanfordHead;
std::shared_ptr<Volume> head() { return test::stanfordHead(); }

Camera camera() {
    Camera c;
    c.width = c.height = 128;
    c.azimuth_deg = 30;
    c.elevation_deg = 10;
    return c;
}

using test::boneTf;

// The plain march: no empty-space skipping, no early termination.
RenderSettings plainMarch(double step, bool split, bool preint) {
    RenderSettings s;
    s.step_voxels = step;
    s.split_at_cells = split;
    s.preintegrate = preint;
    s.early_termination = 0;
    s.empty_space_skipping = false;
    return s;
}

// A skipping render `b` against the plain march `a`: fewer samples, within 1e-3 JND (positions along a
// run of uniform steps are accumulated, not recomputed: a few ulps), the same hits and projected maxima
// within 1e-3 operand units (HU or HU/mm).
void expectThePlainMarch(const RenderResult& b, const RenderResult& a, const RenderTables& t, const std::string& what) {
    EXPECT_LT(b.samples, a.samples) << what;
    EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(b.luminance, a.luminance), 1e-3) << what;
    EXPECT_EQ(nonFiniteCount(b.luminance), 0u) << what;
    if (t.kind == OperatorKind::Max) {
        EXPECT_EQ(a.hit, b.hit) << what;
        float worst = 0;
        for (size_t i = 0; i < a.projected.data.size(); ++i)
            worst = std::max(worst, std::abs(a.projected.data[i] - b.projected.data[i]));
        EXPECT_LT(worst, 1e-3f) << what;
    }
}

TEST(CpuRaycasterPaths, SkippingGivesThePlainMarchOnTheCtHead) {
    if (!std::filesystem::exists(kHead)) GTEST_SKIP() << "shared data not found at " << kHead;
    const auto p = test::profile();
    DerivedFields fields(head());
    CpuRaycaster rc;
    struct Case { Operator op; TransferFunction tf; };
    const Case cases[] = {{Operator::Dvr, boneTf(p.jndSteps())},
                          {Operator::SumValue, boneTf(p.jndSteps())},
                          {Operator::MaxValue, linearRamp(fields, Operand::Value, p)},
                          {Operator::MaxGradient, linearRamp(fields, Operand::Gradient, p)}};
    for (const Case& c : cases) {
        const RenderTables t = bind(c.tf, p, c.op, fields);
        for (bool split : {false, true})
            for (bool preint : {false, true})
                for (double step : {0.7, 2.0}) {
                    const RenderSettings plain = plainMarch(step, split, preint);
                    RenderSettings skip = plain;
                    skip.empty_space_skipping = true;
                    const auto a = rc.render(fields, t, camera(), plain);
                    const auto b = rc.render(fields, t, camera(), skip);
                    const std::string what = std::string(toString(c.op)) + (split ? " split" : "") +
                                             (preint ? " preint" : "") + " step " + std::to_string(step);
                    EXPECT_GT(b.skipped_samples, 0u) << what;
                    expectThePlainMarch(b, a, t, what);
                }
    }
}

TEST(CpuRaycasterPaths, CutsGiveThePlainMarchOnTheCtHead) {
    // Crop box, an oblique clip plane and a thick slab, all at non-integer voxel positions, so every
    // march starts and ends mid-cell: each shortcut (empty-space skipping, the uniform-step loop, the
    // cell and step marches, max's neighbour guess) against the plain march under the same cuts.
    // Tolerance as without cuts: 1e-3 JND max, 1e-3 operand units for the projected maxima.
    if (!std::filesystem::exists(kHead)) GTEST_SKIP() << "shared data not found at " << kHead;
    const auto p = test::profile();
    DerivedFields fields(head());
    const Volume& v = fields.volume();
    const Vec3 c = volumeCentre(v);
    Cuts cuts[3];
    cuts[0].crop = CropBox{{c[0] - 61.3, c[1] - 47.7, c[2] - 33.1}, {c[0] + 39.9, c[1] + 70.2, c[2] + 20.6}};
    cuts[1].clips = {HalfSpace{{0.6, -0.3, 0.74}, 0.6 * c[0] - 0.3 * c[1] + 0.74 * c[2] + 3.3},
                     HalfSpace{{-1, 0, 0}, -(c[0] + 51.7)}};
    cuts[2].slab = Slab{{c[0] + 2.2, c[1] - 3.1, c[2] + 1.7}, 21.7, std::nullopt};
    CpuRaycaster rc;
    struct Case { Operator op; TransferFunction tf; };
    const Case cases[] = {{Operator::Dvr, boneTf(p.jndSteps())},
                          {Operator::SumValue, boneTf(p.jndSteps())},
                          {Operator::MaxValue, linearRamp(fields, Operand::Value, p)}};
    for (const Case& cs : cases) {
        const RenderTables t = bind(cs.tf, p, cs.op, fields);
        for (int ci = 0; ci < 3; ++ci)
            for (bool split : {false, true})
                for (bool preint : {false, true})
                    for (double step : {0.7, 2.0}) {
                        if (t.kind == OperatorKind::Max && preint) continue;  // (max is never pre-integrated)
                        RenderSettings plain = plainMarch(step, split, preint);
                        plain.cuts = cuts[ci];
                        RenderSettings skip = plain;
                        skip.empty_space_skipping = true;
                        const auto a = rc.render(fields, t, camera(), plain);
                        const auto b = rc.render(fields, t, camera(), skip);
                        const std::string what = std::string(toString(cs.op)) + " cut " + std::to_string(ci) + (split ? " split" : "") +
                                                 (preint ? " preint" : "") + " step " + std::to_string(step);
                        if (!split && !preint && step == 2.0) {  // once per cut: it cuts something away
                            RenderSettings whole = plain;
                            whole.cuts = {};
                            const auto w = rc.render(fields, t, camera(), whole);
                            EXPECT_LT(a.samples, w.samples) << what;
                            EXPECT_NE(a.luminance.data, w.luminance.data) << what << ": the cut must change the image";
                        }
                        expectThePlainMarch(b, a, t, what);
                    }
    }
}

TEST(CpuRaycasterPaths, MaxSkippingGivesThePlainMarchAtTheFacesAndAlongTheAxes) {
    // Max without plane cuts has a march of its own (fixed-point positions, no clamps in interior
    // cells, midpoints classified per cell, neighbour guesses with two fall-backs). A noise volume
    // whose size is no multiple of the macro cells, with bright voxels on its faces and anisotropic
    // spacing, seen along the axes (direction components of 0), obliquely and in perspective.
    const auto v = test::noiseVolume();
    const auto p = test::profile();
    DerivedFields fields(v);
    const RenderTables t = bind(linearRamp(fields, Operand::Value, p), p, Operator::MaxValue, fields);
    CpuRaycaster rc;
    struct View { double az, el; Camera::Projection proj; };
    for (const View& view : {View{0, 0, Camera::Projection::Orthographic}, View{90, 0, Camera::Projection::Orthographic},
                             View{0, 90, Camera::Projection::Orthographic}, View{33, -21, Camera::Projection::Orthographic},
                             View{200, 47, Camera::Projection::Perspective}}) {
        Camera cam;
        cam.width = 96;
        cam.height = 80;
        cam.azimuth_deg = view.az;
        cam.elevation_deg = view.el;
        cam.projection = view.proj;
        for (double step : {0.45, 1.0, 3.0}) {
            RenderSettings plain;
            plain.step_voxels = step;
            plain.split_at_cells = false;
            plain.empty_space_skipping = false;
            RenderSettings skip = plain;
            skip.empty_space_skipping = true;
            const auto a = rc.render(fields, t, cam, plain);
            const auto b = rc.render(fields, t, cam, skip);
            const std::string what = "az " + std::to_string(view.az) + " el " + std::to_string(view.el) + " step " + std::to_string(step);
            EXPECT_EQ(a.hit, b.hit) << what;
            size_t hits = 0;
            float worst = 0;
            for (size_t i = 0; i < a.projected.data.size(); ++i) {
                hits += a.hit[i];
                worst = std::max(worst, std::abs(a.projected.data[i] - b.projected.data[i]));
            }
            EXPECT_GT(hits, 1000u) << what;
            EXPECT_LT(worst, 1e-3f) << what;  // HU
            // (No claim on samples here: scattered bright voxels defeat neighbour guesses. The CT head
            // test above checks that skipping saves samples.)
        }
    }
}

TEST(CpuRaycasterPaths, DvrByOpticalDepthEqualsTheTransmittanceProduct) {
    // Σ T_k α_k = 1 − Π (1 − α_k) = 1 − e^(−Σ σΔs): the fast path takes the right-hand side, the rich
    // path (any chroma TF, here a* = b* = 0) the left; early termination at T < ε is τ > −ln ε.
    if (!std::filesystem::exists(kHead)) GTEST_SKIP() << "shared data not found at " << kHead;
    const auto p = test::profile();
    DerivedFields fields(head());
    CpuRaycaster rc;
    TransferFunction grey = boneTf(p.jndSteps()), neutral = grey;
    neutral.a_star = PiecewiseLinear{{{0, 0}, {4000, 0}}};
    const RenderTables tg = bind(grey, p, Operator::Dvr, fields), tn = bind(neutral, p, Operator::Dvr, fields);
    ASSERT_FALSE(tg.chroma);
    ASSERT_TRUE(tn.chroma);
    for (bool preint : {false, true}) {
        RenderSettings s;
        s.step_voxels = 1;
        s.preintegrate = preint;
        s.split_at_cells = false;
        const auto a = rc.render(fields, tg, camera(), s);
        const auto b = rc.render(fields, tn, camera(), s);
        EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(b.luminance, a.luminance), 1e-3) << (preint ? "preint" : "plain");
        EXPECT_GT(compareInJnd(a.luminance, Image(128, 128, 1, float(tg.black_cd_m2))).max, 100) << "the image shows the bone";
    }
}

}  // namespace
}  // namespace hdrvr
