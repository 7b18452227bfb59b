// Transfer functions in JND space and their binding: piecewise-linear evaluation, the DVR log mapping
// (Eq. 4: a slab of D_ref reaches its target), the sum/max luminance tables, pre-integration tables.
#include "hdr/perception/gsdf.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrvr {
namespace {

TEST(PiecewiseLinear, EvaluatesWithEdgeRows) {
    PiecewiseLinear p;
    EXPECT_EQ(p(5), 0.0);  // no points
    p.points = {{0, 10}, {10, 20}, {10, 50}, {20, 0}};
    struct Row { double x, y; } rows[] = {{-1e9, 10}, {0, 10}, {5, 15}, {9.999, 19.999}, {10, 50}, {15, 25}, {20, 0}, {1e9, 0}};
    for (auto r : rows) EXPECT_NEAR(p(r.x), r.y, 1e-9) << "x " << r.x;
    EXPECT_EQ(p(std::nan("")), 10.0);  // NaN in: the first point, never NaN out
}

TEST(PiecewiseLinear, RefusesDecreasingOrNonFinitePoints) {
    PiecewiseLinear p;
    p.points = {{1, 0}, {0, 1}};
    EXPECT_THROW(p.validate("tf"), InputError);
    p.points = {{0, std::nan("")}};
    EXPECT_THROW(p.validate("tf"), InputError);
}

TEST(Bind, DvrExtinctionTakesAReferenceSlabToItsTargetOnEveryDisplay) {
    // Closed form: L_black + L_A·(1 − exp(−σ·D_ref)) = L(level) within 1e-6 JND below the peak cap.
    for (const char* name : {"hdr-projector-2700", "hdr-led-8500", "lcd-desktop-300", "lcd-medical-800", "hdr10-pq-1000"}) {
        const auto p = test::profile(name);
        DerivedFields f(test::constantVolume(2, 2, 2, 0));
        TransferFunction tf;
        tf.level.points = {{0, 0}};
        BindOptions o;
        o.reference_mm = 7.5;
        const RenderTables t = bind(tf, p, Operator::Dvr, f, o);
        for (double lvl = 0; lvl < t.level_max - 0.01; lvl += 7.3) {
            const double sigma = t.extinctionForLevel(lvl);
            ASSERT_TRUE(std::isfinite(sigma));
            const double L = t.black_cd_m2 + t.above_black_cd_m2 * -std::expm1(-sigma * 7.5);
            EXPECT_NEAR(jndTable().index(L) - t.jnd_min, lvl, 1e-6) << name << " level " << lvl;
        }
        EXPECT_EQ(t.extinctionForLevel(0), 0.0);
        EXPECT_TRUE(std::isfinite(t.sigma_cap));
    }
}

TEST(Bind, SumAndMaxTablesGoThroughTheGsdfOnce) {
    const auto p = test::profile();
    auto v = test::constantVolume(3, 1, 1, 0);
    v->hu = {0, 50, 100};
    DerivedFields f(v);
    TransferFunction tf;
    tf.level.points = {{0, 0}, {100, 900}};
    const RenderTables sum = bind(tf, p, Operator::SumValue, f);
    const RenderTables mx = bind(tf, p, Operator::MaxValue, f);
    for (double x : {0.0, 25.0, 50.0, 100.0}) {
        const double L = p.luminanceAtLevel(9 * x).cd_m2;
        EXPECT_NEAR(mx.quantity.at(x), L, 1e-3 * L) << x;  // table interpolation: 4096 nodes
        EXPECT_NEAR(sum.quantity.at(x), L - p.minLuminance().cd_m2, 1e-3 * L) << x;
    }
    EXPECT_EQ(sum.quantity.at(0), 0.0f);
    EXPECT_NEAR(mx.quantity.at(0), p.minLuminance().cd_m2, 1e-6);
    // Default sum reference length: the box diagonal (3 × 1 × 1 mm).
    EXPECT_NEAR(sum.reference_mm, std::sqrt(11.0), 1e-12);
}

TEST(Bind, PreintegrationTableIsTheExactMeanOfTheTabulatedQuantity) {
    const auto p = test::profile();
    auto v = test::constantVolume(2, 1, 1, 0);
    v->hu = {0, 10};
    DerivedFields f(v);
    TransferFunction tf;
    tf.level.points = {{2, 0}, {3, 500}, {6, 500}, {6.5, 0}};
    const RenderTables t = bind(tf, p, Operator::Dvr, f);
    for (auto [a, b] : {std::pair{0.0, 10.0}, {2.5, 2.6}, {7.0, 1.0}, {4.0, 4.0}}) {
        double numeric = 0;
        const int n = 200000;
        for (int i = 0; i < n; ++i) numeric += t.quantity.at(a + (b - a) * (i + 0.5) / n);
        numeric /= n;
        EXPECT_NEAR(t.quantity_integral.mean(a, b), numeric, 1e-5 * (1 + numeric)) << a << " " << b;
    }
}

TEST(Bind, RefusesMismatchedOrMalformedTfs) {
    const auto p = test::profile();
    DerivedFields f(test::constantVolume(2, 2, 2, 0));
    TransferFunction tf;
    tf.level.points = {{0, 10}};
    EXPECT_THROW(bind(tf, p, Operator::SumGradient, f), InputError);  // operand value ≠ gradient
    tf.level.points = {{0, -1}};
    EXPECT_THROW(bind(tf, p, Operator::Dvr, f), InputError);
    tf.level.points = {{0, 10}};
    tf.context = ContextTf{};
    EXPECT_THROW(bind(tf, p, Operator::MaxValue, f), InputError);
    tf.context.reset();
    BindOptions o;
    o.table_size = 1;
    EXPECT_THROW(bind(tf, p, Operator::Dvr, f, o), InputError);
}

TEST(Bind, LevelsAboveTheDisplayAreClampedNotPassedOn) {
    const auto p = test::profile();
    DerivedFields f(test::constantVolume(2, 2, 2, 0));
    TransferFunction tf;
    tf.level.points = {{0, 1e9}};
    const RenderTables t = bind(tf, p, Operator::MaxValue, f);
    EXPECT_NEAR(t.quantity.y[0], p.maxLuminance().cd_m2, 1e-3);
    const RenderTables d = bind(tf, p, Operator::Dvr, f);
    EXPECT_EQ(d.capped_nodes, d.quantity.y.size());
    EXPECT_FLOAT_EQ(d.quantity.y[0], static_cast<float>(d.sigma_cap));
}

}  // namespace
}  // namespace hdrvr
