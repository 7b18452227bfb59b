// The CPU ray caster's marching paths on the real CT head: each shortcut gives the image of the plain
// march. Empty-space skipping (macro-cell DDA, distance-field jumps, the max operator's coarse blocks
// and neighbour guess), the tight loop for uniform steps, and DVR by optical depth alone (no chroma,
// shading or context) against the transmittance product the rich path keeps.
#include "render/auto_tf.h"
#include "render/cpu_raycaster.h"
#include "render/image_compare.h"
#include "render/raw_volume.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace hdrvr {
namespace {

const std::filesystem::path kHead = std::filesystem::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead";

std::shared_ptr<Volume> head() {
    static std::shared_ptr<Volume> v = std::make_shared<Volume>(readStanfordCtHead(kHead));
    return v;
}

Camera camera() {
    Camera c;
    c.width = c.height = 128;
    c.azimuth_deg = 30;
    c.elevation_deg = 10;
    return c;
}

// The bench's DVR TF (bench render): air and soft tissue transparent, bone bright.
TransferFunction boneTf(double steps) {
    TransferFunction tf;
    tf.level.points = {{900, 0}, {1000, 0.15 * steps}, {1150, 0.2 * steps}, {1300, 0.2 * steps}, {1600, 0.95 * steps}};
    return tf;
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
                    RenderSettings plain;
                    plain.step_voxels = step;
                    plain.split_at_cells = split;
                    plain.preintegrate = preint;
                    plain.early_termination = 0;
                    plain.empty_space_skipping = false;
                    RenderSettings skip = plain;
                    skip.empty_space_skipping = true;
                    const auto a = rc.render(fields, t, camera(), plain);
                    const auto b = rc.render(fields, t, camera(), skip);
                    const std::string what = std::string(toString(c.op)) + (split ? " split" : "") +
                                             (preint ? " preint" : "") + " step " + std::to_string(step);
                    EXPECT_GT(b.skipped_samples, 0u) << what;
                    EXPECT_LT(b.samples, a.samples) << what;
                    // Positions along a run of uniform steps are accumulated, not recomputed: a few ulps.
                    EXPECT_LT(jndDifference(a.luminance, b.luminance).max, 1e-3) << what;
                    EXPECT_EQ(nonFiniteCount(b.luminance), 0u) << what;
                    if (t.kind == OperatorKind::Max) {
                        EXPECT_EQ(a.hit, b.hit) << what;
                        float worst = 0;
                        for (size_t i = 0; i < a.projected.data.size(); ++i)
                            worst = std::max(worst, std::abs(a.projected.data[i] - b.projected.data[i]));
                        EXPECT_LT(worst, 1e-3f) << what;  // operand units (HU or HU/mm)
                    }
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
        EXPECT_LT(jndDifference(a.luminance, b.luminance).max, 1e-3) << (preint ? "preint" : "plain");
        EXPECT_GT(jndDifference(a.luminance, Image(128, 128, 1, float(tg.black_cd_m2))).max, 100) << "the image shows the bone";
    }
}

}  // namespace
}  // namespace hdrvr
