// Automatic TFs: JND-space ramp, histogram equalization (data space, image space; degenerate
// histograms), focus+context remapping (paper §4).
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrvr {
namespace {

TEST(AutoTf, LinearRampSpansTheDisplaysJnds) {
    const auto p = test::profile();
    auto v = test::constantVolume(4, 1, 1, 0);
    v->hu = {-100, 0, 100, 300};
    DerivedFields f(v);
    const TransferFunction tf = linearRamp(f, Operand::Value, p);
    EXPECT_EQ(tf.level(-100), 0.0);
    EXPECT_EQ(tf.level(300), double(p.jndSteps()));
    EXPECT_NEAR(tf.level(100), 0.5 * p.jndSteps(), 1e-9);
}

TEST(AutoTf, EqualizingAUniformHistogramGivesTheRamp) {
    Histogram h;
    h.lo = 0;
    h.hi = 100;
    h.counts.assign(100, 10);
    h.total = 1000;
    const PiecewiseLinear eq = equalizeHistogram(h, 990);
    // Tolerance: one bin's share (10 JND) — the first bin is mapped to 0 by construction.
    for (double x = 0; x <= 100; x += 5) EXPECT_NEAR(eq(x), 9.9 * x, 10.0) << x;
    EXPECT_EQ(eq(100), 990.0);
}

TEST(AutoTf, EqualizationSpreadsASkewedPopulationEvenly) {
    // 90 % of voxels in [0, 10), 10 % in [10, 100): the equalized TF spends ~90 % of the JNDs on [0, 10).
    Histogram h;
    h.lo = 0;
    h.hi = 100;
    h.counts.assign(100, 0);
    for (int i = 0; i < 10; ++i) h.counts[i] = 900;
    for (int i = 10; i < 100; ++i) h.counts[i] = 100;
    h.total = 9000 + 9000;
    const PiecewiseLinear eq = equalizeHistogram(h, 1000);
    EXPECT_NEAR(eq(10), 1000.0 * (9000 - 900) / (18000 - 900), 1e-6);
    EXPECT_NEAR(eq(100), 1000.0, 1e-9);
}

TEST(AutoTf, DegenerateHistogramsGiveDefinedTfs) {
    const auto p = test::profile();
    // Constant volume: one value → the top level.
    DerivedFields c(test::constantVolume(3, 3, 3, 42));
    const TransferFunction tc = jndHistogramEqualize(c, Operand::Value, p);
    EXPECT_EQ(tc.level(42), double(p.jndSteps()));
    // Two-valued: the lower → 0, the upper → top.
    auto v = test::constantVolume(4, 4, 4, 0);
    for (size_t i = 0; i < v->hu.size(); i += 3) v->hu[i] = 1000;
    DerivedFields t(v);
    const TransferFunction tt = jndHistogramEqualize(t, Operand::Value, p);
    EXPECT_EQ(tt.level(0), 0.0);
    EXPECT_EQ(tt.level(1000), double(p.jndSteps()));
    // Constant gradient (0 everywhere) of the constant volume.
    const TransferFunction tg = jndHistogramEqualize(c, Operand::Gradient, p);
    EXPECT_EQ(tg.level(0), double(p.jndSteps()));
    // Empty histogram: constant 0.
    Histogram empty;
    empty.counts.assign(8, 0);
    EXPECT_EQ(equalizeHistogram(empty, 500)(3), 0.0);
}

TEST(AutoTf, DataSpaceEqualizationLeavesPaddingOut) {
    const auto p = test::profile();
    auto v = test::constantVolume(10, 10, 1, -3000);  // mostly padding
    for (int i = 0; i < 10; ++i) v->hu[i] = float(i * 10);
    v->padding = -3000.0f;
    DerivedFields f(v);
    const TransferFunction tf = jndHistogramEqualize(f, Operand::Value, p, 10);
    EXPECT_EQ(tf.level.points.front().x, 0.0);  // the range starts at the lowest non-padding value
    // Bin 5 ends at 54: 6 of 10 voxels at or below, minus the first bin: (6 − 1)/(10 − 1). Were the 90
    // padding voxels counted, the first bin would hold 91 of 100 and this would be (96 − 91)/9 of 100.
    EXPECT_NEAR(tf.level(54), p.jndSteps() * 5.0 / 9.0, 1e-9);
}

TEST(AutoTf, ImageSpaceEqualizationOfMaxIsExact) {
    // max commutes with the monotone equalized TF: re-applying it to the projected maxima equals
    // rendering with it (bit-identical), and the image's levels are spread evenly.
    const auto p = test::profile();
    auto v = test::constantVolume(16, 16, 16, 0);
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) v->hu[v->index(i, j, k)] = float(i * i + k);
    DerivedFields f(v);
    CpuRaycaster rc;
    Camera cam;
    cam.width = cam.height = 24;
    const RenderTables ramp = bind(linearRamp(f, Operand::Value, p), p, Operator::MaxValue, f);
    const RenderResult first = rc.render(f, ramp, cam, {});
    const TransferFunction eq = jndHistogramEqualizeProjected(first, Operand::Value, p);
    const RenderTables te = bind(eq, p, Operator::MaxValue, f);
    const Image reapplied = applyMaxTf(first, te);
    const RenderResult direct = rc.render(f, te, cam, {});
    EXPECT_EQ(reapplied.data, direct.luminance.data);
    // Levels of hit pixels: roughly uniform over 0 … steps (each quarter holds 25 % ± 10 %).
    int quarter[4] = {0, 0, 0, 0}, hits = 0;
    for (size_t i = 0; i < first.hit.size(); ++i)
        if (first.hit[i]) {
            ++hits;
            ++quarter[std::min(3, int(4 * te.levelOf(reapplied.data[i]) / (p.jndSteps() + 1)))];
        }
    for (int q = 0; q < 4; ++q) EXPECT_NEAR(double(quarter[q]) / hits, 0.25, 0.10) << "quarter " << q;
    EXPECT_THROW(jndHistogramEqualizeProjected(direct.hit.empty() ? direct : RenderResult{}, Operand::Value, p), InputError);
}

TEST(AutoTf, FocusContextMapsFocusAboveTheBudgetAndContextBelow) {
    const auto p = test::profile();
    auto v = test::constantVolume(32, 8, 8, 0);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 32; ++i) v->hu[v->index(i, j, k)] = float(i < 16 ? i * 10 : 500 + i);
    DerivedFields f(v);
    TransferFunction user;
    user.level.points = {{400, 0}, {500, 300}, {600, 900}};
    FocusContextOptions o;
    const TransferFunction fc = focusContextRemap(user, f, p, o);
    ASSERT_TRUE(fc.context.has_value());
    const double steps = p.jndSteps();
    EXPECT_EQ(fc.level(100), 0.0);  // not focus
    EXPECT_NEAR(fc.level(500), 400 + 300 * (steps - 400) / steps, 1e-9);
    EXPECT_NEAR(fc.level(600), 400 + 900 * (steps - 400) / steps, 1e-9);
    EXPECT_NEAR(fc.level(400.0001), 400, 1.0);  // just inside the focus: at the budget
    for (double g = 0; g < 1000; g += 7) {
        EXPECT_GE(fc.context->gradient_level(g), 0.0);
        EXPECT_LE(fc.context->gradient_level(g), 400.0);
    }
    // A fixed gradient range maps linearly.
    o.gradient_lo = 2;
    o.gradient_hi = 12;
    const TransferFunction fixed = focusContextRemap(user, f, p, o);
    EXPECT_NEAR(fixed.context->gradient_level(7), 200, 1e-9);
    // Budget from the histogram: within 10 … 50 % of the steps.
    o.budget_from_histogram = true;
    const TransferFunction fromHist = focusContextRemap(user, f, p, o);
    EXPECT_GE(fromHist.context->budget, 0.1 * steps - 1);
    EXPECT_LE(fromHist.context->budget, 0.5 * steps + 1);
    // The result binds and renders for DVR and sum.
    CpuRaycaster rc;
    Camera cam;
    cam.width = cam.height = 12;
    for (Operator op : {Operator::Dvr, Operator::SumValue}) {
        const RenderResult r = rc.render(f, bind(fc, p, op, f), cam, {});
        for (float L : r.luminance.data) ASSERT_TRUE(std::isfinite(L));
    }
}

TEST(AutoTf, FocusContextRefusesAnEmptyFocusOrABadBudget) {
    const auto p = test::profile();
    DerivedFields f(test::constantVolume(4, 4, 4, 0));
    TransferFunction user;
    user.level.points = {{0, 0}, {10, 0}};
    EXPECT_THROW(focusContextRemap(user, f, p), InputError);
    user.level.points = {{0, 0}, {10, 100}};
    FocusContextOptions o;
    o.budget_jnd = p.jndSteps();
    EXPECT_THROW(focusContextRemap(user, f, p, o), InputError);
    user.operand = Operand::Gradient;
    EXPECT_THROW(focusContextRemap(user, f, p), InputError);
}

}  // namespace
}  // namespace hdrvr
