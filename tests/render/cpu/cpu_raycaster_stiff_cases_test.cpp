// Stiff and extreme cases: extinction up to 1e6/mm, targets at peak and at black, a display
// spanning 1e-3 … 1e4 cd/m², degenerate volumes (1×1×1, one slice), values of ±1e12, anisotropic
// spacing, padding. Everywhere: no NaN or Inf, errors bounded as stated per test; the first ones
// also through the cubic march in every SIMD variant the CPU runs.
#include "hdr/perception/gsdf.h"
#include "hdr/perception/jnd_error.h"
#include "render/analytic_scenes.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/cpu/cubic_batch.h"
#include "render/image_compare.h"
#include "support/jnd_expect.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace hdrvr {
namespace {

Camera smallCamera(int n = 16) {
    Camera c;
    c.width = c.height = n;
    return c;
}

void expectFinite(const RenderResult& r, const std::string& what) {
    EXPECT_EQ(nonFiniteCount(r.luminance), 0u) << what;
    if (!r.a_star.empty()) {
        EXPECT_EQ(nonFiniteCount(r.a_star), 0u) << what;
    }
}

// `check(name, settings)` for `base` and for the cubic march (both kinds of maximum: the viewer's full
// quality) with the scalar march and each SIMD kernel the CPU runs (the others printed as not run);
// the level renders used before is restored.
template <class Check>
void forEachMarch(const RenderSettings& base, Check&& check) {
    check(std::string("steps"), base);
    const cpu::SimdLevel saved = cpu::activeSimdLevel();
    RenderSettings cubic = base;
    cubic.cubic_cells = true;
    for (cpu::SimdLevel level : {cpu::SimdLevel::Scalar, cpu::SimdLevel::Avx2, cpu::SimdLevel::Avx512}) {
        const std::string name = std::string("cubic ") + cpu::simdLevelName(level);
        if (!cpu::simdLevelSupported(level)) {
            std::cout << "[ NOT RUN  ] " << name << ": this CPU does not report it\n";
            continue;
        }
        cpu::forceSimdLevel(level);
        check(name, cubic);
        RenderSettings samples = cubic;  // (max: the split march's samples; the other operators ignore it)
        samples.cubic_max_step_voxels = 1.0 / 8;
        check(name + ", max over the split march's samples", samples);
    }
    cpu::forceSimdLevel(saved);
}

// Every operator, with its JND-linear ramp, edge-on, face-on and oblique, by every march: finite.
void expectEveryOperatorFinite(const std::shared_ptr<Volume>& v, const std::string& what) {
    const auto p = test::profile();
    DerivedFields fs(v);
    CpuRaycaster rc;
    for (const OperatorInfo& info : kOperators) {
        const RenderTables ts = bind(linearRamp(fs, info.operand, p), p, info.op, fs);
        forEachMarch({}, [&](const std::string& march, const RenderSettings& s) {
            for (double el : {0.0, 90.0, 33.0}) {
                Camera c = smallCamera(12);
                c.elevation_deg = el;
                expectFinite(rc.render(fs, ts, c, s), what + " " + toString(info.op) + ", " + march);
            }
        });
    }
}

TEST(StiffCases, ExtinctionUpToOneMillionPerMm) {
    // D_ref = 1e-5 mm sends the top level to σ ≈ 1e6/mm; steps of 0.5 mm then have σ·Δs ≈ 5e5. The image
    // must be finite and, through a constant volume, reach the capped target: within 1e-3 JND (the peak
    // margin) + 0.02 JND (early termination) of the top level.
    const auto p = test::profile();
    DerivedFields f(test::constantVolume(8, 8, 8, 1));
    TransferFunction tf;
    tf.level.points = {{1, 1e6}};
    BindOptions o;
    o.reference_mm = 1e-5;
    const RenderTables t = bind(tf, p, Operator::Dvr, f, o);
    EXPECT_GT(t.sigma_cap, 1e5);
    EXPECT_LT(t.sigma_cap, 1e7);
    CpuRaycaster rc;
    for (bool pre : {false, true}) {
        RenderSettings base;
        base.preintegrate = pre;
        forEachMarch(base, [&](const std::string& march, const RenderSettings& s) {
            const RenderResult r = rc.render(f, t, smallCamera(), s);
            expectFinite(r, "sigma 1e6, " + march);
            const float centre = r.luminance.at(8, 8);
            EXPECT_NEAR(jndTable().index(centre) - t.jnd_min, t.level_max, 1e-3 + 0.02) << march;
        });
    }
}

TEST(StiffCases, TargetsExactlyAtPeakAndAtBlack) {
    // Black: exactly L_black (σ = 0). Peak: within the peak margin (1e-3 JND) + early termination.
    const auto p = test::profile("hdr-led-8500");
    DerivedFields f(test::constantVolume(6, 6, 6, 5));
    CpuRaycaster rc;
    for (Operator op : {Operator::Dvr, Operator::SumValue, Operator::MaxValue}) {
        for (double level : {0.0, p.jndMax().value - p.jndMin().value}) {
            TransferFunction tf;
            tf.level.points = {{5, level}};
            BindOptions o;
            o.reference_mm = 1.0;  // thinner than the volume: the sum clips, and counts it
            const RenderTables t = bind(tf, p, op, f, o);
            forEachMarch({}, [&](const std::string& march, const RenderSettings& s) {
                const std::string what = std::string(toString(op)) + ", " + march;
                const RenderResult r = rc.render(f, t, smallCamera(), s);
                expectFinite(r, what);
                const float c = r.luminance.at(8, 8);
                if (level == 0) {
                    EXPECT_EQ(c, static_cast<float>(p.minLuminance().cd_m2)) << what;
                } else {
                    EXPECT_NEAR(jndTable().index(c) - t.jnd_min, t.level_max, 0.03) << what;
                    EXPECT_LE(c, p.maxLuminance().cd_m2 * (1 + 1e-6)) << what;
                }
            });
        }
    }
}

TEST(StiffCases, DisplaySpanningMilliToTenThousandCdM2) {
    // A display from 1e-3 to 1e4 cd/m² (both GSDF extensions in use): the slab closed form holds within
    // 0.05 JND at every optical depth and nothing is NaN.
    DisplayProfileSpec spec;
    spec.name = "extreme";
    spec.kind = DisplayKind::Pq;
    spec.peak_cd_m2 = 1e4;
    spec.black_cd_m2 = 1e-3;
    const DisplayProfile p(spec);
    EXPECT_GT(p.jndSteps(), 1000);
    for (double tau : {1e-3, 0.1, 3.0, 50.0}) {
        auto s = slabScene(p, tau, 16, 16);
        DerivedFields f(s.volume);
        const RenderTables t = bind(s.tf, p, s.op, f, s.bind);
        computeExpected(s, t);
        CpuRaycaster rc;
        const RenderResult r = rc.render(f, t, s.camera, {});
        expectFinite(r, "extreme display");
        EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(r.luminance, s.expected, &s.mask), 0.05) << "tau " << tau;
    }
}

TEST(StiffCases, OneVoxelAndOneSliceVolumes) {
    // Sum through a 1×1×1 volume of 2 mm: the chord is the box (2 mm) where the ray crosses it; exact
    // to float. A one-slice volume renders finitely for every operator.
    const auto p = test::profile();
    auto one = test::constantVolume(1, 1, 1, 7, {2, 2, 2});
    DerivedFields f1(one);
    TransferFunction tf;
    tf.level.points = {{7, 500}};
    BindOptions o;
    o.reference_mm = 2.0;
    const RenderTables t = bind(tf, p, Operator::SumValue, f1, o);
    Camera cam = smallCamera(9);
    cam.zoom = 1.8;
    CpuRaycaster rc;
    // (In the cubic march's kernels: no upper corner along any axis, unpaired gathers, held fractions.)
    forEachMarch({}, [&](const std::string& march, const RenderSettings& s) {
        const RenderResult r = rc.render(f1, t, cam, s);
        expectFinite(r, "1x1x1, " + march);
        EXPECT_NEAR(jndTable().index(r.luminance.at(4, 4)) - t.jnd_min, 500.0, 1e-3) << march;
    });

    auto slice = test::constantVolume(12, 10, 1, 0, {0.5, 0.5, 3});
    for (size_t i = 0; i < slice->hu.size(); ++i) slice->hu[i] = float(i % 7);
    expectEveryOperatorFinite(slice, "one slice");
}

TEST(StiffCases, ValuesAtTheLimitAVolumeMayHold) {
    // Neighbouring voxels of +1e12, −1e12 and 0 (what a volume may hold): every operator renders
    // finitely, steps and the cubic march alike.
    auto v = test::constantVolume(10, 9, 8, 0);
    for (size_t i = 0; i < v->hu.size(); ++i) v->hu[i] = i % 3 == 0 ? 1e12f : i % 3 == 1 ? -1e12f : 0.f;
    expectEveryOperatorFinite(v, "values of ±1e12");
}

TEST(StiffCases, AnisotropicSpacingUsesMillimetres) {
    // A constant 10×10×4 box of 0.4 × 0.4 × 5 mm viewed from above (along −z): every ray crosses 20 mm;
    // sum with D_ref = 20 mm reproduces the TF level exactly (tolerance 1e-3 JND, float).
    const auto p = test::profile();
    auto v = test::constantVolume(10, 10, 4, 3, {0.4, 0.4, 5.0});
    DerivedFields f(v);
    TransferFunction tf;
    tf.level.points = {{3, 640}};
    BindOptions o;
    o.reference_mm = 20.0;
    const RenderTables t = bind(tf, p, Operator::SumValue, f, o);
    Camera c = smallCamera(16);
    c.elevation_deg = 90;
    c.zoom = 4;  // the 4 × 4 mm footprint fills the view
    CpuRaycaster rc;
    for (double step : {0.5, 0.3, 2.0}) {
        RenderSettings s;
        s.step_voxels = step;
        const RenderResult r = rc.render(f, t, c, s);
        EXPECT_NEAR(r.step_mm, 0.4 * step, 1e-12);
        EXPECT_NEAR(jndTable().index(r.luminance.at(8, 8)) - t.jnd_min, 640.0, 1e-3) << "step " << step;
    }
}

TEST(StiffCases, PaddingIsEmptyEvenWhenTheTfWouldShowIt) {
    // Padding −2000 inside a volume whose TF is bright at −2000: padding rays stay black, for DVR, sum
    // and max; a max ray through padding only is not a hit.
    const auto p = test::profile();
    auto v = test::constantVolume(8, 8, 8, -2000);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 4; i < 8; ++i) v->hu[v->index(i, j, k)] = 100;
    v->padding = -2000.0f;
    DerivedFields f(v);
    TransferFunction tf;
    tf.level.points = {{-2000, 900}, {100, 900}};
    CpuRaycaster rc;
    Camera c = smallCamera(16);
    c.zoom = 1.7;
    for (Operator op : {Operator::Dvr, Operator::SumValue, Operator::MaxValue}) {
        const RenderTables t = bind(tf, p, op, f);
        const RenderResult r = rc.render(f, t, c, {});
        expectFinite(r, toString(op));
        EXPECT_EQ(r.luminance.at(3, 8), static_cast<float>(p.minLuminance().cd_m2)) << toString(op) << " padding side";
        EXPECT_GT(r.luminance.at(12, 8), 10 * p.minLuminance().cd_m2) << toString(op) << " data side";
        if (op == Operator::MaxValue) {
            EXPECT_EQ(r.hit[8 * 16 + 3], 0);
        }
    }
}

TEST(StiffCases, ChromaIsFiniteAndLeavesLuminanceAlone) {
    const auto p = test::profile();
    auto s = sphereScene(p, 2.0, 16, 16);
    DerivedFields f(s.volume);
    TransferFunction grey = s.tf, colour = s.tf;
    colour.a_star = PiecewiseLinear{{{-10, 60}, {10, -40}}};
    colour.b_star = PiecewiseLinear{{{0, 30}}};
    CpuRaycaster rc;
    const RenderResult g = rc.render(f, bind(grey, p, s.op, f, s.bind), s.camera, {});
    const RenderResult c = rc.render(f, bind(colour, p, s.op, f, s.bind), s.camera, {});
    expectFinite(c, "chroma");
    EXPECT_TRUE(g.a_star.empty());
    EXPECT_EQ(g.luminance.data, c.luminance.data);
    EXPECT_NEAR(c.b_star.at(8, 8), 30.0, 1e-4);
}

TEST(StiffCases, ShadingIsLimitedToItsJndBudget) {
    // Phong factor s ∈ [0, 1] may lower a pixel by at most limit_jnd JNDs (homogeneous slab: exactly
    // limit·(1 − s)); with limit 0 the image is unchanged.
    const auto p = test::profile();
    auto s = sphereScene(p, 4.0, 24, 24);
    DerivedFields f(s.volume);
    const RenderTables t = bind(s.tf, p, s.op, f, s.bind);
    CpuRaycaster rc;
    RenderSettings plain, shaded, zero;
    shaded.shading.enabled = true;
    shaded.shading.limit_jnd = 20;
    zero.shading.enabled = true;
    zero.shading.limit_jnd = 0;
    const RenderResult a = rc.render(f, t, s.camera, plain);
    const RenderResult b = rc.render(f, t, s.camera, shaded);
    const RenderResult z = rc.render(f, t, s.camera, zero);
    expectFinite(b, "shaded");
    EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(a.luminance, z.luminance), 1e-3);
    const JndErrorStats d = compareInJnd(b.luminance, a.luminance);
    EXPECT_GT(d.max, 1.0);
    EXPECT_PRED_FORMAT2(test::jndMaxAtMost, d, 20.0 + 0.05);
}

}  // namespace
}  // namespace hdrvr
