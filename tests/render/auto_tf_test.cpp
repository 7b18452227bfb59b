// Automatic TFs: JND-space ramp, histogram equalization (data space, image space; degenerate
// histograms), focus+context remapping (paper §4).
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/head_phantom_volume.h"
#include "render/io/raw_volume.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>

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

// Three classes, as air, soft tissue and bone in a CT head: 50 % at -1000, 35 % at 40 ± 20, 15 %
// spread over 900 … 1100.
std::shared_ptr<Volume> threeClassVolume() {
    auto v = test::constantVolume(20, 20, 20, -1000);
    for (size_t i = 0; i < v->hu.size(); ++i) {
        const size_t r = i % 100;
        if (r >= 50 && r < 85) v->hu[i] = float(20 + (r - 50) * 40.0 / 35.0);
        if (r >= 85) v->hu[i] = float(900 + (r - 85) * 200.0 / 15.0 + double(i % 7));
    }
    return v;
}

TEST(AutoTf, AFocusRangeMakesThoseValuesTheFocusWhateverTheUserTf) {
    const auto p = test::profile();
    auto v = test::constantVolume(32, 8, 8, 0);
    for (size_t i = 0; i < v->hu.size(); ++i) v->hu[i] = float((i % 32) * 40);
    DerivedFields f(v);
    const double steps = p.jndSteps(), budget = 300, k = (steps - budget) / steps;
    TransferFunction user;
    user.level.points = {{400, 0}, {800, 600}, {1200, 600}};
    FocusContextOptions o;
    o.budget_jnd = budget;
    o.focus_range = ValueRange{200, 1000};
    const TransferFunction fc = focusContextRemap(user, f, p, o);
    ASSERT_TRUE(fc.context.has_value());
    // Rows: value, expected level. Outside the range context (0) though the user TF is 600 at 1100;
    // inside at the budget where the user TF is 0 (300 HU), above it where the user TF rises. The ends
    // are steps (a sample exactly at one takes either side): the rows are a thousandth inside or out.
    const std::pair<double, double> rows[] = {{100, 0},          {199.999, 0},      {200.001, budget},
                                              {300, budget},     {400, budget},     {600, budget + k * 300},
                                              {800, budget + k * 600}, {999.999, budget + k * 600}, {1000.001, 0},
                                              {1100, 0},         {-5000, 0},        {1e9, 0}};
    for (const auto& [x, want] : rows) EXPECT_NEAR(fc.level(x), want, 1e-6) << "value " << x;
    // The user TF may be zero everywhere: the range alone is the focus, at the budget.
    user.level.points = {{0, 0}, {10, 0}};
    const TransferFunction flat = focusContextRemap(user, f, p, o);
    EXPECT_NEAR(flat.level(500), budget, 1e-9);
    EXPECT_EQ(flat.level(1100), 0.0);
    // A range that is not one is refused, naming it.
    for (const ValueRange bad : {ValueRange{500, 500}, ValueRange{600, 500}, ValueRange{std::nan(""), 500},
                                 ValueRange{0, INFINITY}}) {
        o.focus_range = bad;
        try {
            focusContextRemap(user, f, p, o);
            ADD_FAILURE() << "accepted " << bad.lo << " … " << bad.hi;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("focus range"), std::string::npos) << e.what();
        }
    }
}

TEST(AutoTf, TheOtsuFocusIsTheDenseClassOfDvrAutoTf) {
    // threeClassVolume: the suggestion starts at t2 and ends at the top of the histogram.
    const auto p = test::profile();
    DerivedFields f(threeClassVolume());
    const auto range = otsuFocusRange(f);
    ASSERT_TRUE(range);
    EXPECT_DOUBLE_EQ(range->lo, dvrAutoTf(f, p).t2);
    EXPECT_DOUBLE_EQ(range->hi, f.histogram(Operand::Value, 256).hi);
    EXPECT_GT(range->lo, 60.0);
    EXPECT_LE(range->lo, 900.0 + 1e-9);
    // A constant volume has no classes: no suggestion.
    EXPECT_FALSE(otsuFocusRange(DerivedFields(test::constantVolume(4, 4, 4, 100))));
}

// The stated error of a simplified curve, recomputed by sampling both curves densely (and at the exact
// curve's points, where the largest difference of two polylines lies).
CurveDifference sampledDifference(const PiecewiseLinear& a, const PiecewiseLinear& b) {
    const double lo = b.points.front().x, hi = b.points.back().x;
    CurveDifference d;
    const int n = 200000;
    for (int i = 0; i <= n; ++i) {
        const double e = std::abs(a(lo + (hi - lo) * i / n) - b(lo + (hi - lo) * i / n));
        d.max = std::max(d.max, e);
        d.mean += (i == 0 || i == n ? 0.5 : 1.0) * e / n;
    }
    for (const ControlPoint& p : b.points) d.max = std::max(d.max, std::abs(a(p.x) - b(p.x)));
    return d;
}

void expectEditableEqualization(const DerivedFields& f, double boundMaxJnd, double boundMeanJnd, const char* what) {
    const auto p = test::profile();
    const TransferFunction exact = jndHistogramEqualize(f, Operand::Value, p);
    ASSERT_GT(exact.level.points.size(), size_t(kEditableTfPoints)) << what;
    const SimplifiedCurve s = simplifyCurve(exact.level, kEditableTfPoints);
    EXPECT_LE(s.curve.points.size(), size_t(kEditableTfPoints)) << what;
    EXPECT_EQ(s.curve.points.front().x, exact.level.points.front().x) << what;
    EXPECT_EQ(s.curve.points.back().x, exact.level.points.back().x) << what;
    const CurveDifference d = sampledDifference(s.curve, exact.level);
    // The sampled maximum includes every vertex, so it is the exact one; the mean's trapezoid sum of
    // |d| over 200000 steps is within 1e-3 JND of the exact integral for these curves.
    EXPECT_NEAR(s.max_jnd, d.max, 1e-9) << what;
    EXPECT_NEAR(s.mean_jnd, d.mean, 1e-3) << what;
    EXPECT_LT(s.max_jnd, boundMaxJnd) << what << ": " << exact.level.points.size() << " points → " << s.curve.points.size();
    EXPECT_LT(s.mean_jnd, boundMeanJnd) << what;
    std::cout << what << ": " << exact.level.points.size() << " points → " << s.curve.points.size() << ", max " << s.max_jnd
              << " JND, mean " << s.mean_jnd << " JND\n";
}

TEST(AutoTf, SimplifyingKeepsTheEndsAndStatesItsExactError) {
    // A parabola sampled at 101 points: the optimal 4-point approximation's error is known to be
    // below the 3-point one's, and the stated error is the true one.
    PiecewiseLinear par;
    for (int i = 0; i <= 100; ++i) par.points.push_back({double(i), 0.01 * i * i});
    const SimplifiedCurve s3 = simplifyCurve(par, 3), s4 = simplifyCurve(par, 4);
    EXPECT_EQ(s3.curve.points.size(), 3u);
    EXPECT_EQ(s4.curve.points.size(), 4u);
    EXPECT_LT(s4.max_jnd, s3.max_jnd);
    // A chord of x² over a width w deviates by w²/4 · 0.01 at its middle: 3 points over [0, 100] split
    // at 50 give 25²·0.01 = 6.25; the optimum is no worse.
    EXPECT_LE(s3.max_jnd, 6.25 + 1e-9);
    EXPECT_NEAR(s3.max_jnd, sampledDifference(s3.curve, par).max, 1e-9);
    // A curve that already has few points comes back unchanged, with zero error.
    const SimplifiedCurve same = simplifyCurve(s4.curve, 16);
    EXPECT_EQ(same.curve.points.size(), 4u);
    EXPECT_EQ(same.max_jnd, 0.0);
    // Collinear points collapse to the two ends.
    PiecewiseLinear line;
    for (int i = 0; i <= 50; ++i) line.points.push_back({double(i), 3.0 * i});
    EXPECT_EQ(simplifyCurve(line, 16).curve.points.size(), 2u);
    EXPECT_THROW(simplifyCurve(line, 1), Error);
}

TEST(AutoTf, EditableEqualizationOfTheHeadPhantomIsCloseToTheExactOne) {
    DerivedFields f(std::make_shared<Volume>(headPhantomVolume({96, 96, 64}, {2.4, 2.4, 3.0})));
    expectEditableEqualization(f, 3.0, 1.5, "head phantom");
}

TEST(AutoTf, EditableEqualizationOfTheStanfordCtHeadIsCloseToTheExactOne) {
    const std::filesystem::path head = std::filesystem::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead";
    if (!std::filesystem::exists(head)) GTEST_SKIP() << "shared data not found at " << head;
    DerivedFields f(std::make_shared<Volume>(readStanfordCtHead(head)));
    expectEditableEqualization(f, 10.0, 5.0, "Stanford CT head");
}

TEST(AutoTf, DvrAutoTfVeilsTheSoftClassAndEqualizesTheDenseOne) {
    // threeClassVolume: t1 falls between air and tissue, t2 between tissue and bone.
    const auto p = test::profile();
    DerivedFields f(threeClassVolume());
    const DvrAutoTf a = dvrAutoTf(f, p, 0.12);
    EXPECT_GT(a.t1, -1000.0);
    EXPECT_LT(a.t1, 20.0);
    EXPECT_GT(a.t2, 60.0);
    EXPECT_LE(a.t2, 900.0 + 1e-9);
    const double top = p.jndSteps(), veil = 0.12 * top;
    EXPECT_EQ(a.tf.level(-1000), 0.0);  // air transparent
    EXPECT_NEAR(a.tf.level(40), veil, 1e-9);  // soft tissue: the veil
    EXPECT_NEAR(a.tf.level(1110), top, 1e-9);
    // Above t2 the levels follow the dense class's population: it is spread evenly over 900 … 1100,
    // so the middle of it is about halfway between the veil and the top (one sixteenth's tolerance).
    EXPECT_NEAR(a.tf.level(1000), veil + 0.5 * (top - veil), (top - veil) / 16);
    for (size_t i = 1; i < a.tf.level.points.size(); ++i) EXPECT_GE(a.tf.level.points[i].y, a.tf.level.points[i - 1].y) << i;
    // Editable as the equalizations are.
    EXPECT_LE(simplifyCurve(a.tf.level, kEditableTfPoints).curve.points.size(), size_t(kEditableTfPoints));
}

}  // namespace
}  // namespace hdrvr
