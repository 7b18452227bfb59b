// The CPU reference ray caster against closed forms (analytic_scenes.h): homogeneous slab and sphere
// (DVR, several optical depths), constant cube (sum and max, exact).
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

struct SceneRun {
    JndErrorStats err;
    RenderResult result;
};

SceneRun renderScene(AnalyticScene& s, const DisplayProfile& p, RenderSettings settings) {
    DerivedFields fields(s.volume);
    const RenderTables t = bind(s.tf, p, s.op, fields, s.bind);
    computeExpected(s, t);
    CpuRaycaster rc;
    SceneRun r{{}, rc.render(fields, t, s.camera, settings)};
    r.err = compareInJnd(r.result.luminance, s.expected, &s.mask);
    EXPECT_EQ(nonFiniteCount(r.result.luminance), 0u) << s.name;
    return r;
}

TEST(CpuRaycaster, SlabMatchesClosedFormAtEveryOpticalDepth) {
    const auto p = test::profile();
    // Tolerance: 0.05 JND max. The slab's distance field is linear along the ray, so both samplings
    // are exact up to float rounding and the table's edge placement.
    for (double tau : {0.01, 0.1, 1.0, 4.0, 16.0, 64.0}) {
        for (bool pre : {false, true}) {
            auto s = slabScene(p, tau, 24, 24);
            RenderSettings rs;
            rs.preintegrate = pre;
            const SceneRun r = renderScene(s, p, rs);
            EXPECT_PRED_FORMAT2(test::jndMaxBelow, r.err, 0.05) << "tau " << tau << " preintegrated " << pre;
        }
    }
}

TEST(CpuRaycaster, SphereMatchesClosedFormPreintegrated) {
    // Tolerance: p99 < 0.5 JND, max < 1 JND with pre-integration at the default step (0.25 voxel), rim
    // pixels (chord < 8 voxels) excluded; plain sampling of a hard-edged TF only within 5 JND p99 (its
    // error is the step position of the surface crossing, which the accuracy benchmark tabulates).
    const auto p = test::profile();
    for (double tau : {0.1, 1.0, 8.0, 64.0}) {
        for (bool pre : {false, true}) {
            auto s = sphereScene(p, tau, 48, 48);
            RenderSettings rs;
            rs.preintegrate = pre;
            const SceneRun r = renderScene(s, p, rs);
            if (pre) {
                EXPECT_PRED_FORMAT2(test::jndP99Below, r.err, 0.5) << "tau " << tau;
                EXPECT_PRED_FORMAT2(test::jndMaxBelow, r.err, 1.0) << "tau " << tau;
            } else {
                EXPECT_PRED_FORMAT2(test::jndP99Below, r.err, 5.0) << "tau " << tau;
            }
        }
    }
}

TEST(CpuRaycaster, SkippingAndEarlyTerminationDoNotChangeTheImage) {
    // Empty-space skipping is exact by construction (a skipped step would have contributed 0), so the
    // image is bit-identical; early termination at transmittance 1e-4 changes a pixel by at most
    // 1e-4·L_A (0.27 cd/m² on the projector, < 0.02 JND there).
    const auto p = test::profile();
    auto s = sphereScene(p, 8.0, 40, 40);
    DerivedFields fields(s.volume);
    const RenderTables t = bind(s.tf, p, s.op, fields, s.bind);
    CpuRaycaster rc;
    RenderSettings all, none;
    none.empty_space_skipping = false;
    none.early_termination = 0;
    const auto a = rc.render(fields, t, s.camera, all);
    const auto b = rc.render(fields, t, s.camera, none);
    EXPECT_GT(a.skipped_samples, 0u);
    EXPECT_LT(a.samples, b.samples);
    EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(a.luminance, b.luminance), 0.02);
    RenderSettings skipOnly = none;
    skipOnly.empty_space_skipping = true;
    const auto c = rc.render(fields, t, s.camera, skipOnly);
    EXPECT_EQ(c.luminance.data, b.luminance.data);
}

TEST(CpuRaycaster, ConstantCubeSumAndMaxAreExact) {
    const auto p = test::profile();
    for (Operator op : {Operator::SumValue, Operator::MaxValue}) {
        for (double level : {0.0, 1.0, 300.0, 961.0}) {
            auto s = constantCubeScene(p, op, level, 12, 32);
            for (bool pre : {false, true}) {
                RenderSettings rs;
                rs.preintegrate = pre;
                rs.step_voxels = 0.37;  // not a divisor of any chord
                const SceneRun r = renderScene(s, p, rs);
                EXPECT_PRED_FORMAT2(test::jndMaxBelow, r.err, 1e-3) << toString(op) << " level " << level;
            }
        }
    }
}

}  // namespace
}  // namespace hdrvr

namespace hdrvr {
namespace {

TEST(CpuRaycaster, SumImageMaxNormalizationPutsTheBrightestPixelAtTheTfTop) {
    const auto p = test::profile();
    auto s = sphereScene(p, 1.0, 16, 16);
    DerivedFields f(s.volume);
    TransferFunction tf;
    tf.level.points = {{-100, 0}, {100, 700}};
    BindOptions o;
    o.sum_normalization = SumNormalization::ImageMax;
    const RenderTables t = bind(tf, p, Operator::SumValue, f, o);
    CpuRaycaster rc;
    const RenderResult r = rc.render(f, t, s.camera, {});
    const float brightest = *std::max_element(r.luminance.data.begin(), r.luminance.data.end());
    // The TF's top level over the data (the field spans ±4.8 mm of the TF's ±100): 0.01 JND (table, float).
    const double top = *std::max_element(t.level.y.begin(), t.level.y.end());
    EXPECT_LT(top, 700.0);
    EXPECT_NEAR(t.levelOf(brightest), top, 0.01);
    EXPECT_EQ(r.clipped_pixels, 0u);
}

TEST(CpuRaycaster, ProgressReportsAndCancels) {
    const auto p = test::profile();
    auto s = slabScene(p, 1.0, 16, 16);
    DerivedFields f(s.volume);
    const RenderTables t = bind(s.tf, p, s.op, f, s.bind);
    CpuRaycaster rc;
    RenderSettings rs;
    double last = 0;
    rs.progress = [&](double fraction, std::string_view) {
        last = std::max(last, fraction);
        return true;
    };
    rc.render(f, t, s.camera, rs);
    EXPECT_GT(last, 0.0);
    EXPECT_LE(last, 1.0);
    rs.progress = [](double, std::string_view) { return false; };
    EXPECT_THROW(rc.render(f, t, s.camera, rs), Cancelled);
    rs.progress = nullptr;
    rs.step_voxels = 0;
    EXPECT_THROW(rc.render(f, t, s.camera, rs), InputError);
    rs.step_voxels = 0.5;
    for (const double bad : {-0.125, 0.001, 100.0, std::numeric_limits<double>::quiet_NaN()}) {
        rs.cubic_max_step_voxels = bad;
        try {
            rc.render(f, t, s.camera, rs);
            ADD_FAILURE() << "cubic max step " << bad << " accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("expected 0 (the exact maximum) or"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace hdrvr
