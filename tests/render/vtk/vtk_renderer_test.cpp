// The VTK GPU render path against the CPU reference: for every operator, on the head
// phantom's voxels on a rotated, padded, anisotropic grid and on the Stanford CT head, at 512×512, the
// GPU luminance image matches the CPU reference within 1 JND at p99 and 3 JND max, with no NaN/Inf.
// Needs an X server (CTest label `xserver`; the README's test command runs ctest under xvfb-run).
// Each comparison prints its figures: "[gpu-vs-cpu] <scene> <case>: p99 … max … mean … JND".
#include "core/error.h"
#include "hdr/perception/jnd_error.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/head_phantom_volume.h"
#include "render/image_compare.h"
#include "render/io/raw_volume.h"
#include "render/vtk/vtk_renderer.h"
#ifdef HDRVR_TEST_PHANTOM
#include "dicom/head_phantom.h"
#endif
#include "support/render_scenes.h"
#include "support/jnd_expect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

namespace hdrvr {
namespace {

// One renderer (one OpenGL context, one compiled shader) for the whole suite.
VtkGpuRenderer& gpu() {
    static VtkGpuRenderer r;
    return r;
}

// The built-in head phantom's voxels (render/head_phantom_volume.h: skin, fat, skull with diploë,
// grey and white matter, ventricles, sinuses, teeth; partial-volume edges) on an anisotropic grid
// over its 200 × 200 × 160 mm field, the axes rotated 12° about z, and the field outside a cylinder
// padding (−2048), as a scanner's reconstruction circle leaves it.
std::shared_ptr<Volume> syntheticHead(int n = 112, int nz = 56) {
    auto v = std::make_shared<Volume>(headPhantomVolume({n, n, nz}, {200.0 / n, 200.0 / n, 160.0 / nz}));
    const double a = 12 * std::numbers::pi / 180;
    v->axis = {{{std::cos(a), std::sin(a), 0}, {-std::sin(a), std::cos(a), 0}, {0, 0, 1}}};
    v->padding = -2048.0f;
    const double c = 0.5 * (n - 1);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                if ((i - c) * (i - c) + (j - c) * (j - c) > std::pow(0.49 * n, 2)) v->hu[v->index(i, j, k)] = -2048.0f;
    v->description = "synthetic CT head";
    return v;
}

std::shared_ptr<Volume> stanfordHead() {
    const std::filesystem::path dir = std::filesystem::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead";
    if (!isStanfordCtHeadFolder(dir)) return nullptr;
    return std::make_shared<Volume>(readStanfordCtHead(dir));
}

struct Compared {
    JndErrorStats err;
    RenderResult cpu, gpu;
};

size_t countAbove(const Image& map, float limit) {
    size_t n = 0;
    for (float e : map.data) n += e > limit;
    return n;
}

// Renders both and compares; prints the figures. Every pixel must be within 3 JND (none exempt).
// The sample counts are printed beside the CPU's; the CPU's skipping (distance-field jumps, max
// guesses) is not the GPU's, so they are compared where both do the same work (SampleCounts).
Compared compare(const std::string& label, const DerivedFields& fields, const RenderTables& t, const Camera& cam,
                 const RenderSettings& s) {
    Compared c;
    CpuRaycaster cpu;
    c.cpu = cpu.render(fields, t, cam, s);
    c.gpu = gpu().render(fields, t, cam, s);
    Image map;
    c.err = compareInJnd(c.gpu.luminance, c.cpu.luminance, nullptr, &map);
    const size_t above1 = countAbove(map, 1.0f), above3 = countAbove(map, 3.0f);
    std::printf("[gpu-vs-cpu] %s: p99 %.4f max %.4f mean %.5f JND (worst at %d,%d; %zu px > 1 JND, %zu px > 3 JND), "
                "non-finite %zu; cpu %.3f s, gpu %.3f s (draw %.3f s); samples gpu/cpu %llu/%llu, skipped %llu/%llu\n",
                label.c_str(), c.err.p99, c.err.max, c.err.mean, c.err.worst_x, c.err.worst_y, above1, above3,
                nonFiniteCount(c.gpu.luminance), c.cpu.seconds, c.gpu.seconds, gpu().lastDrawSeconds(),
                static_cast<unsigned long long>(c.gpu.samples), static_cast<unsigned long long>(c.cpu.samples),
                static_cast<unsigned long long>(c.gpu.skipped_samples),
                static_cast<unsigned long long>(c.cpu.skipped_samples));
    std::fflush(stdout);
    EXPECT_EQ(nonFiniteCount(c.gpu.luminance), 0u) << label;
    EXPECT_PRED_FORMAT2(test::jndP99AtMost, c.err, 1.0) << label;
    EXPECT_PRED_FORMAT2(test::jndMaxAtMost, c.err, 3.0) << label << ": " << above3 << " px above 3 JND";
    EXPECT_EQ(c.err.nonfinite, 0u) << label;
    EXPECT_GT(c.gpu.samples, 0u) << label;
    return c;
}

Camera camera512(double az = 0, double el = 0, Camera::Projection p = Camera::Projection::Orthographic) {
    Camera c;
    c.width = c.height = 512;
    c.azimuth_deg = az;
    c.elevation_deg = el;
    c.projection = p;
    c.zoom = 1.1;
    return c;
}

// The operator cases run on both volumes. `lo`/`hi`: the DVR ramp over the value.
// `variants`: also plain (midpoint) sampling, perspective and chroma for DVR.
void runOperatorSuite(const std::string& scene, std::shared_ptr<Volume> vol, double dvrLo, double dvrHi,
                      double step, bool variants) {
    const auto p = test::profile();
    DerivedFields fields(vol);
    RenderSettings s;
    s.step_voxels = step;
    const Camera cam = camera512(25, 15);
    const double top = p.jndSteps();
    do {
        SCOPED_TRACE("dvr");
        const auto tf = linearRamp(Operand::Value, dvrLo, dvrHi, 0.9 * top);
        const auto t = bind(tf, p, Operator::Dvr, fields);
        const Compared plain = compare(scene + " dvr (pre-integrated)", fields, t, cam, s);
        // Phong shading limited to 30 JND (CpuRaycaster's): the same bounds, and it must visibly change
        // the image (else the comparison would test nothing).
        RenderSettings shaded = s;
        shaded.shading.enabled = true;
        shaded.shading.limit_jnd = 30;
        const Compared sh = compare(scene + " dvr shaded (30 JND)", fields, t, cam, shaded);
        const JndErrorStats effect = compareInJnd(sh.cpu.luminance, plain.cpu.luminance);
        std::printf("[gpu-vs-cpu] %s shading effect (cpu shaded vs unshaded): p99 %.2f max %.2f JND\n", scene.c_str(),
                    effect.p99, effect.max);
        EXPECT_GT(effect.p99, 3.0) << "shading changed the image by less than 3 JND at p99";
        EXPECT_PRED_FORMAT2(test::jndMaxAtMost, effect, 30.0 + 1.0) << "shading darkened by more than its 30 JND limit";
        if (!variants) break;
        RenderSettings mid = s;
        mid.preintegrate = false;
        compare(scene + " dvr (midpoint)", fields, t, cam, mid);
        compare(scene + " dvr perspective", fields, t, camera512(-40, 30, Camera::Projection::Perspective), s);
    } while (false);
    if (variants) {
        SCOPED_TRACE("dvr chroma");
        auto tf = linearRamp(Operand::Value, dvrLo, dvrHi, 0.9 * top);
        tf.a_star = PiecewiseLinear{{{dvrLo, 0.0}, {dvrHi, 40.0}}};
        tf.b_star = PiecewiseLinear{{{dvrLo, 30.0}, {dvrHi, -20.0}}};
        const auto t = bind(tf, p, Operator::Dvr, fields);
        const auto c = compare(scene + " dvr chroma", fields, t, cam, s);
        double worst = 0;
        for (size_t i = 0; i < c.cpu.a_star.data.size(); ++i)
            worst = std::max({worst, std::abs(double(c.cpu.a_star.data[i]) - c.gpu.a_star.data[i]),
                              std::abs(double(c.cpu.b_star.data[i]) - c.gpu.b_star.data[i])});
        std::printf("[gpu-vs-cpu] %s dvr chroma: max |Δa*|,|Δb*| %.4f\n", scene.c_str(), worst);
        std::fflush(stdout);
        EXPECT_LE(worst, 0.5) << "a*/b* differ by more than 0.5 (ΔE*ab units)";
    }
    for (const OperatorInfo& info : kOperators) {  // every sum operator of the table
        if (info.kind != OperatorKind::Sum) continue;
        const Operator op = info.op;
        SCOPED_TRACE(toString(op));
        const auto tf = jndHistogramEqualize(fields, operandOf(op), p);
        BindOptions bo;
        bo.sum_normalization = SumNormalization::ImageMax;
        compare(scene + " " + toString(op), fields, bind(tf, p, op, fields, bo), cam, s);
    }
    for (const OperatorInfo& info : kOperators) {  // every max operator of the table
        if (info.kind != OperatorKind::Max) continue;
        const Operator op = info.op;
        SCOPED_TRACE(toString(op));
        const auto tf = linearRamp(fields, operandOf(op), p);
        const auto c = compare(scene + " " + toString(op), fields, bind(tf, p, op, fields), cam, s);
        // Image-space histogram equalization from each path's own projected maxima, applied with applyMaxTf.
        const auto eqCpu = bind(jndHistogramEqualizeProjected(c.cpu, operandOf(op), p), p, op, fields);
        const auto eqGpu = bind(jndHistogramEqualizeProjected(c.gpu, operandOf(op), p), p, op, fields);
        Image map;
        const JndErrorStats e = compareInJnd(applyMaxTf(c.gpu, eqGpu), applyMaxTf(c.cpu, eqCpu), nullptr, &map);
        const size_t above3 = countAbove(map, 3.0f);
        std::printf("[gpu-vs-cpu] %s %s equalized (image space): p99 %.4f max %.4f JND (%zu px > 3 JND)\n",
                    scene.c_str(), toString(op), e.p99, e.max, above3);
        EXPECT_PRED_FORMAT2(test::jndP99AtMost, e, 1.0);
        EXPECT_PRED_FORMAT2(test::jndMaxAtMost, e, 3.0) << above3 << " px above 3 JND";
        size_t hitDiff = 0;
        for (size_t i = 0; i < c.cpu.hit.size(); ++i) hitDiff += c.cpu.hit[i] != c.gpu.hit[i];
        EXPECT_LE(hitDiff, c.cpu.hit.size() / 1000) << "hit masks differ in " << hitDiff << " pixels";
    }
    {
        SCOPED_TRACE("focus+context");
        const auto user = linearRamp(Operand::Value, dvrLo, dvrHi, top);
        const auto tf = focusContextRemap(user, fields, p);
        compare(scene + " dvr focus+context", fields, bind(tf, p, Operator::Dvr, fields), cam, s);
        compare(scene + " sum-value focus+context", fields, bind(tf, p, Operator::SumValue, fields), cam, s);
    }
    if (variants) {
        // Shaded sum of the gradient (normals from the value field, uploaded beside the operand) and
        // shaded focus+context (midpoint sampling, context samples shaded at the focus TF's level).
        SCOPED_TRACE("shaded sum-gradient, focus+context");
        RenderSettings shaded = s;
        shaded.shading.enabled = true;
        shaded.shading.limit_jnd = 20;
        const auto tf = jndHistogramEqualize(fields, Operand::Gradient, p);
        BindOptions bo;
        bo.sum_normalization = SumNormalization::ImageMax;
        compare(scene + " sum-gradient shaded (20 JND)", fields, bind(tf, p, Operator::SumGradient, fields, bo), cam,
                shaded);
        const auto fc = focusContextRemap(linearRamp(Operand::Value, dvrLo, dvrHi, top), fields, p);
        compare(scene + " dvr focus+context shaded (20 JND)", fields, bind(fc, p, Operator::Dvr, fields), cam, shaded);
    }
}

TEST(VtkGpuRenderer, MatchesCpuOnSyntheticHead) {
    runOperatorSuite("synthetic", syntheticHead(), 200, 1500, 0.5, true);
}

#ifdef HDRVR_TEST_PHANTOM
// The built-in phantom (the default volume), read back through the DICOM importer: padding-free,
// anisotropic (1.25 × 1.25 × 2.5 mm), partial-volume boundaries; bone and teeth above soft tissue.
TEST(VtkGpuRenderer, MatchesCpuOnTheBuiltInPhantom) {
    runOperatorSuite("phantom", std::make_shared<Volume>(dicom::loadDefaultPhantom()), 100, 1600, 0.5, false);
}
#endif

TEST(VtkGpuRenderer, MatchesCpuOnStanfordCtHead) {
    auto vol = stanfordHead();
    if (!vol) GTEST_SKIP() << "the Stanford CT head is not in " HDRVR_SHARED_DATA "/vol_stanford_cthead";
    // Step 1 voxel (1 mm; the default is 1/4) to keep the run short on llvmpipe; both paths use the same
    // step and the default cell splitting, pre-integration and skipping.
    runOperatorSuite("cthead", vol, 1300, 2600, 1.0, false);
}

// Crop box, clip planes and thick slab (render/cuts.h) on the synthetic head, whose axes are rotated
// and spacing anisotropic (the shader takes the planes in its voxel frame): CPU = GPU within 1 JND
// at p99 and 3 JND max, as without cuts, and each cut visibly changes the image (p99 > 3 JND vs uncut).
TEST(VtkGpuRenderer, MatchesCpuUnderCropClipAndSlab) {
    const auto p = test::profile();
    DerivedFields fields(syntheticHead());
    const Volume& v = fields.volume();
    const Vec3 c = volumeCentre(v);
    Cuts crop, clip, slab, all;
    crop.crop = CropBox{{c[0] - 61.3, c[1] - 77.7, c[2] - 33.1}, {c[0] + 19.9, c[1] + 70.2, c[2] + 40.6}};
    clip.clips = {HalfSpace{{0.6, -0.3, 0.74}, 0.6 * c[0] - 0.3 * c[1] + 0.74 * c[2] + 3.3}, HalfSpace{{0, 0, -1}, -(c[2] + 30.7)}};
    slab.slab = Slab{{c[0] + 2.2, c[1] - 3.1, c[2] + 1.7}, 31.7, std::nullopt};
    all.crop = CropBox{{c[0] - 95.3, c[1] - 77.7, c[2] - 43.1}, {c[0] + 19.9, c[1] + 70.2, c[2] + 40.6}};  // the skull's left side kept
    all.clips = {HalfSpace{{-0.6, 0.3, -0.74}, -clip.clips[0].offset}};  // the other side of the first clip plane
    all.slab = Slab{slab.slab->centre, 61.3, Vec3{0.2, 1, -0.1}};
    Camera cam = camera512(25, 15);
    cam.width = cam.height = 256;
    RenderSettings s;
    s.step_voxels = 0.5;
    const double top = p.jndSteps();
    const auto dvr = bind(linearRamp(Operand::Value, 200, 1500, 0.9 * top), p, Operator::Dvr, fields);
    const auto sum = bind(jndHistogramEqualize(fields, Operand::Value, p), p, Operator::SumValue, fields);
    const auto mip = bind(linearRamp(fields, Operand::Value, p), p, Operator::MaxValue, fields);
    struct Case { const char* name; const RenderTables* t; const Cuts* cuts; };
    for (const Case& k : {Case{"dvr crop", &dvr, &crop}, Case{"sum-value clip", &sum, &clip}, Case{"max-value slab", &mip, &slab},
                          Case{"dvr crop+clip+slab", &dvr, &all}, Case{"max-value crop", &mip, &crop}}) {
        RenderSettings cut = s;
        cut.cuts = *k.cuts;
        const Compared r = compare(std::string("synthetic ") + k.name, fields, *k.t, cam, cut);
        const RenderResult whole = CpuRaycaster().render(fields, *k.t, cam, s);
        EXPECT_GT(compareInJnd(r.cpu.luminance, whole.luminance).p99, 3.0) << k.name << ": the cut must change the image";
        const auto seen = std::count_if(r.cpu.luminance.data.begin(), r.cpu.luminance.data.end(),
                                        [&](float L) { return L > float(k.t->black_cd_m2) + 1; });
        EXPECT_GT(seen, 1000) << k.name << ": the cut must leave something to compare (" << seen << " px above black)";
    }
}

// Max operators sample every plane through voxel centres where the ray crosses it (the kink of
// trilinear interpolation). A sheet of 1000 HU on the voxel plane y = 7 (0 elsewhere), seen along +y
// (azimuth 0, elevation 0): the kink sample on the sheet reads 1000 exactly; the step midpoints around
// it read 1000·(1 − |Δy|) ≤ 1000·(1 − h/2). With h = 0.25 voxel the crossing (7.5 voxels from the
// entry at y = −0.5) lands exactly on a step boundary, where float rounding used to drop the kink
// sample with the zero-length piece before it. (CpuRaycaster drops it there too, in double: a
// crossing within 1e-9·h of a step boundary loses its kink sample — reported to the lead; so the
// CPU is compared only at h = 0.35, where the sheet's crossing, 21.43 steps in, meets no boundary.)
TEST(VtkGpuRenderer, MaxTakesTheKinkSampleOnAStepBoundary) {
    const auto p = test::profile();
    auto vol = test::constantVolume(16, 16, 16, 0.0f);
    for (int k = 0; k < 16; ++k)
        for (int i = 0; i < 16; ++i) vol->hu[vol->index(i, 7, k)] = 1000.0f;
    DerivedFields fields(vol);
    const auto t = bind(linearRamp(Operand::Value, 0, 1000, 500), p, Operator::MaxValue, fields);
    Camera cam = camera512();
    cam.width = cam.height = 64;
    for (double step : {0.25, 0.35}) {
        SCOPED_TRACE("step " + std::to_string(step));
        RenderSettings s;
        s.step_voxels = step;
        const RenderResult g = gpu().render(fields, t, cam, s);
        size_t hits = 0;
        float lowest = 2000.0f;
        for (size_t i = 0; i < g.hit.size(); ++i)
            if (g.hit[i]) {
                ++hits;
                lowest = std::min(lowest, g.projected.data[i]);
            }
        const RenderResult c = CpuRaycaster().render(fields, t, cam, s);
        float cpuLowest = 2000.0f;
        for (size_t i = 0; i < c.hit.size(); ++i)
            if (c.hit[i]) cpuLowest = std::min(cpuLowest, c.projected.data[i]);
        std::printf("[gpu-vs-cpu] sheet along +y, step %.2f: lowest projected max gpu %.4f cpu %.4f (%zu hit px)\n",
                    step, lowest, cpuLowest, hits);
        EXPECT_GT(hits, 1000u);
        EXPECT_NEAR(lowest, 1000.0f, 0.01f) << "a ray missed the kink sample on the sheet";
        if (step != 0.25) {
            EXPECT_NEAR(cpuLowest, 1000.0f, 0.01f);
        }
    }
}

// RenderResult::samples / skipped_samples of the GPU path, counted per ray in the shader: without
// skipping and early termination every piece of every step is evaluated by both paths, so the counts
// must agree with the CPU's (float rounding can add or drop a zero-length piece where a plane crossing
// meets a step boundary: measured ≤ 7 in 1.7 million; asserted to 1e-3); with skipping the GPU must
// report skipped steps and evaluate fewer samples.
TEST(VtkGpuRenderer, SampleCounts) {
    const auto p = test::profile();
    DerivedFields fields(syntheticHead(48, 24));
    Camera cam = camera512(25, 15);
    cam.width = cam.height = 128;
    for (Operator op : {Operator::Dvr, Operator::SumValue, Operator::MaxGradient}) {
        SCOPED_TRACE(toString(op));
        const auto tf = op == Operator::Dvr ? linearRamp(Operand::Value, 200, 1500, 500) : linearRamp(fields, operandOf(op), p);
        const auto t = bind(tf, p, op, fields);
        RenderSettings all;
        all.empty_space_skipping = false;
        all.early_termination = 0;
        all.preintegrate = false;
        const RenderResult g = gpu().render(fields, t, cam, all), c = CpuRaycaster().render(fields, t, cam, all);
        std::printf("[gpu-vs-cpu] samples without skipping, %s: gpu %llu cpu %llu\n", toString(op),
                    static_cast<unsigned long long>(g.samples), static_cast<unsigned long long>(c.samples));
        EXPECT_GT(c.samples, 10000u);
        EXPECT_NEAR(double(g.samples) / double(c.samples), 1.0, 1e-3);
        EXPECT_EQ(g.skipped_samples, 0u);
        RenderSettings skip = all;
        skip.empty_space_skipping = true;
        const RenderResult gs = gpu().render(fields, t, cam, skip);
        EXPECT_GT(gs.skipped_samples, 0u);
        EXPECT_LT(gs.samples, g.samples);
    }
}

TEST(VtkGpuRenderer, LevelOfDetailCancelAndCallback) {
    const auto p = test::profile();
    DerivedFields fields(syntheticHead(48, 24));
    const auto t = bind(linearRamp(Operand::Value, 200, 1500, 500), p, Operator::Dvr, fields);
    Camera cam = camera512();
    cam.width = cam.height = 128;
    RenderSettings s;
    int calls = 0;
    gpu().setRenderCallback([&](const RenderResult& r) {
        ++calls;
        EXPECT_EQ(r.luminance.width, 128);
    });
    gpu().setInteracting(true, 4);
    const RenderResult coarse = gpu().render(fields, t, cam, s);
    gpu().setInteracting(false);
    const RenderResult fine = gpu().render(fields, t, cam, s);
    EXPECT_EQ(calls, 2);
    EXPECT_EQ(coarse.luminance.width, 128);
    EXPECT_GT(coarse.step_mm, fine.step_mm);
    // Pixel replication: every 4×4 block of the coarse image is constant.
    EXPECT_EQ(coarse.luminance.at(4, 8), coarse.luminance.at(7, 11));
    gpu().setRenderCallback({});
    gpu().cancel();
    EXPECT_THROW(gpu().render(fields, t, cam, s), Cancelled);
    RenderSettings stop = s;
    stop.progress = [](double f, std::string_view) { return f < 0.5; };
    EXPECT_THROW(gpu().render(fields, t, cam, stop), Cancelled);
    // After a cancel the next render works and matches.
    const RenderResult again = gpu().render(fields, t, cam, s);
    EXPECT_EQ(again.luminance.data, fine.luminance.data);
}

TEST(VtkGpuRenderer, RejectsBadSettings) {
    const auto p = test::profile();
    DerivedFields fields(syntheticHead(16, 8));
    const auto t = bind(linearRamp(Operand::Value, 200, 1500, 500), p, Operator::Dvr, fields);
    RenderSettings s;
    s.step_voxels = 0;
    EXPECT_THROW(gpu().render(fields, t, camera512(), s), InputError);
    s.step_voxels = 0.5;
    s.shading.enabled = true;
    s.shading.limit_jnd = -1;
    EXPECT_THROW(gpu().render(fields, t, camera512(), s), InputError);
    Camera bad = camera512();
    bad.zoom = 0;
    EXPECT_THROW(gpu().render(fields, t, bad, RenderSettings{}), InputError);
}

}  // namespace
}  // namespace hdrvr
