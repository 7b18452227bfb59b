// The cubic march (render/cpu/march_cubic.h): trilinear interpolation along a line in one cell is the
// cubic it builds, its maximum is the dense maximum, the per-cell byte bounds hold, max renders give
// the exact maximum along each ray (dense sampling, faces and margins included) and never less than
// the sampled march; DVR and sum converge to the fine plain march; scenes it does not take render as
// without it.
#include "hdr/perception/jnd_error.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/cpu/cubic_batch.h"
#include "render/cpu/march_cubic.h"
#include "render/head_phantom_volume.h"
#include "render/image_compare.h"
#include "render/io/raw_volume.h"
#include "support/jnd_expect.h"
#include "support/render_scenes.h"
#include "support/stanford_head.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <tuple>

namespace hdrvr {
namespace {

const std::filesystem::path& kHead = test::kStanfordHead;
std::shared_ptr<Volume> head() { return test::stanfordHead(); }

using test::boneTf;

TEST(CellCubic, IsTrilinearInterpolationAlongTheLineAndItsMaximumTheDenseOne) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> value(-1000, 3000);
    std::uniform_real_distribution<double> unit(0, 1), slope(-1.5, 1.5);
    for (int trial = 0; trial < 2000; ++trial) {
        float c[8];
        for (float& x : c) x = value(rng);
        // Corners in the layout Grid reads: x fastest, then y, then z (offsets 1, 2, 4).
        const cpu::CellCorners cc(c, 1, 2, 4);
        double f0[3], fs[3];
        for (int d = 0; d < 3; ++d) {
            f0[d] = unit(rng);
            fs[d] = trial % 5 == 0 && d == 1 ? 0.0 : slope(rng);  // some lines parallel to a face
        }
        double L = 2.0;  // the longest stretch of the line that stays in the cell
        for (int d = 0; d < 3; ++d) {
            if (fs[d] > 0) L = std::min(L, (1 - f0[d]) / fs[d]);
            if (fs[d] < 0) L = std::min(L, -f0[d] / fs[d]);
        }
        const cpu::CellCubic k = cc.along(f0[0], fs[0], f0[1], fs[1], f0[2], fs[2]);
        double dense = -1e300;
        for (int i = 0; i <= 20000; ++i) {
            const double s = L * i / 20000.0;
            const float tri = cpu::trilinear(c, 1, 2, 4, float(f0[0] + s * fs[0]), float(f0[1] + s * fs[1]), float(f0[2] + s * fs[2]));
            if (i % 500 == 0) {
                ASSERT_NEAR(k.at(s), tri, 5e-3) << "trial " << trial << " s " << s;  // float trilinear
            }
            dense = std::max(dense, k.at(s));
        }
        const double m = k.maxOn(L);
        EXPECT_GE(m, dense - 1e-9) << "trial " << trial;
        // The dense grid misses the true maximum by at most |f′|·Δs/2 (a few 1e-4 here).
        EXPECT_LE(m, dense + 1e-2) << "trial " << trial;
        EXPECT_LE(m, std::max({c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]}) + 1e-3) << "between its corners";
    }
}

// The SIMD levels this CPU runs (the scalar march first); the others printed as not run, with why.
std::vector<cpu::SimdLevel> simdLevelsToTest() {
    std::vector<cpu::SimdLevel> levels;
    for (cpu::SimdLevel level : {cpu::SimdLevel::Scalar, cpu::SimdLevel::Avx2, cpu::SimdLevel::Avx512}) {
        if (cpu::simdLevelSupported(level)) levels.push_back(level);
        else std::cout << "[ NOT RUN  ] the " << cpu::simdLevelName(level) << " kernel: this CPU does not report it\n";
    }
    return levels;
}

// One cell per batch through every kernel the CPU runs: random cells of a random grid, random lines,
// the integrand q(x) tabulated as the renderer binds it (4096 nodes over [-1000, 3000], its
// antiderivative exact for the table). `check(kernel result, cell cubic, length, sub-piece tolerance,
// what)` judges each.
template <class Check>
void forEachKernelOnRandomCells(const std::function<double(double)>& integrand, Check&& check) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> value(-200, 1200);
    std::uniform_real_distribution<double> unit(0, 1), slope(-1.2, 1.2);
    const int n = 6;
    std::vector<float> grid(n * n * n);
    for (float& v : grid) v = value(rng);
    const double x0 = -1000, dx = 4000.0 / 4095;
    std::vector<double> F(4096);
    std::vector<float> q(4096), pairs(2 * 4095);
    for (int i = 0; i < 4096; ++i) q[i] = float(integrand(x0 + dx * i));
    F[0] = 0;
    for (int i = 1; i < 4096; ++i) F[i] = F[i - 1] + dx * 0.5 * (double(q[i - 1]) + q[i]);
    for (int i = 0; i + 1 < 4096; ++i) {
        pairs[2 * i] = q[i];
        pairs[2 * i + 1] = q[i + 1];
    }
    cpu::CubicBatchTables t{};
    t.d = grid.data();
    t.ox = 1;
    t.oy = n;
    t.oz = n * n;
    for (int d = 0; d < 3; ++d) {
        t.nTop[d] = n - 1;
        t.base[d] = n - 2;
    }
    t.nzLo = -1e30f;
    t.nzHi = 1e30f;
    t.F = F.data();
    t.q = q.data();
    t.qPairs = pairs.data();
    t.x0 = x0;
    t.dx = dx;
    t.invDx = 1 / dx;
    t.lastNode = 4095;
    t.xLast = x0 + dx * 4095;
    t.F0 = F.front();
    t.q0 = q.front();
    t.FLast = F.back();
    t.qLast = q.back();
    // As the renderer binds it: the slopes' float rounding is no curvature.
    t.slopeNoise = std::ldexp(double(*std::max_element(q.begin(), q.end())), -21) / dx;
    int ran = 0;
    for (cpu::SimdLevel level : simdLevelsToTest()) {
        if (level == cpu::SimdLevel::Scalar) continue;
        ++ran;
        const cpu::CubicBatchKernel kernel = cpu::cubicBatchKernel(level);
        for (int trial = 0; trial < 300; ++trial) {
            // One cell per batch: the ray o + t·dv from the cell's fractions at t = 0.
            const int ci = int(unit(rng) * (n - 1)), cj = int(unit(rng) * (n - 1)), ck = int(unit(rng) * (n - 1));
            cpu::CubicRay r{};
            double fr[3], L = 2.0;
            for (int d = 0; d < 3; ++d) {
                fr[d] = unit(rng);
                r.dv[d] = slope(rng);
                if (r.dv[d] > 0) L = std::min(L, (1 - fr[d]) / r.dv[d]);
                if (r.dv[d] < 0) L = std::min(L, -fr[d] / r.dv[d]);
            }
            r.o[0] = ci + fr[0];
            r.o[1] = cj + fr[1];
            r.o[2] = ck + fr[2];
            cpu::CubicBatch batch{};
            batch.n = 1;
            batch.off[0] = ci + n * (cj + n * ck);
            batch.t[0] = 0;
            batch.L[0] = L;
            batch.ix[0] = ci;
            batch.iy[0] = cj;
            batch.iz[0] = ck;
            const cpu::CellCubic k = cpu::CellCorners(grid.data() + batch.off[0], 1, n, n * n).along(fr[0], r.dv[0], fr[1], r.dv[1], fr[2], r.dv[2]);
            for (double tol : {1e9, 1e-3}) {  // one sub-piece; many
                const cpu::CubicBatchResult got = kernel(t, r, batch, tol);
                ASSERT_EQ(got.cells, 1u);
                check(got.integral, k, L, tol, std::string(cpu::simdLevelName(level)) + " trial " + std::to_string(trial) + " tol " + std::to_string(tol));
            }
        }
    }
    std::cout << "kernels run: " << ran << " of 2\n";
}

// ∫₀^L f(s) ds by 8-point Gauss–Legendre (exact for polynomials of degree ≤ 15).
template <class F>
double gaussLegendre8(F&& f, double L) {
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    double sum = 0;
    for (int i = 0; i < 4; ++i) sum += w[i] * (f(0.5 * L * (1 - x[i])) + f(0.5 * L * (1 + x[i])));
    return 0.5 * L * sum;
}

TEST(CubicBatchKernel, IntegratesALinearIntegrandAlongTheCubicExactly) {
    // Where the integrand is linear in the operand, q = a + b·x, the integral along a cell's cubic
    // x(s) = k0 + k1 s + k2 s² + k3 s³ is a·L + b(k0 L + k1 L²/2 + k2 L³/3 + k3 L⁴/4): the chord's
    // pre-integration and the first-order term of its distance give it exactly (the second-order
    // term is zero: the table does not bend), with one sub-piece or many.
    const double a = 0.02, b = 3e-5;
    forEachKernelOnRandomCells([&](double x) { return a + b * x; }, [&](double got, const cpu::CellCubic& k, double L, double, const std::string& what) {
        const double exact = a * L + b * (k.k0 * L + k.k1 * L * L / 2 + k.k2 * L * L * L / 3 + k.k3 * L * L * L * L / 4);
        EXPECT_NEAR(got, exact, 1e-9 * std::max(1.0, std::abs(exact)) + 2e-7 * L) << what;
    });
}

TEST(CubicBatchKernel, TakesAQuadraticIntegrandsCurvatureFromTheTable) {
    // q = a + b·x + c·x²: what the chord and its first-order term leave is ½ q″ ∫ (cubic − chord)² ds,
    // which the second-order term takes from the table's change of slope along the chord. With one
    // sub-piece per cell the kernel is within a fifth of that term of the exact integral (8-point
    // Gauss–Legendre along the cubic: exact here) wherever the chord spans 20 nodes or more, and
    // within 1e-6 of it with many sub-pieces. Without the term the error is the whole term; without
    // the first-order term's change of slope along the chord, up to twice it.
    const double a = 0.02, b = 3e-5, c = 2e-8;
    int judged = 0;
    forEachKernelOnRandomCells([&](double x) { return a + b * x + c * x * x; }, [&](double got, const cpu::CellCubic& k, double L, double tol, const std::string& what) {
        const double exact = gaussLegendre8([&](double s) { const double x = k.at(s); return a + b * x + c * x * x; }, L);
        const double chordSpan = std::abs(k.at(L) - k.k0);
        const auto g = [&](double s) { const double d = k.at(s) - (k.k0 + (k.at(L) - k.k0) * s / L); return d * d; };
        const double term = c * gaussLegendre8(g, L);
        // (The table is the quadratic at its nodes, linear between them: c·dx²/8 per mm at most.)
        const double tableError = c * 1.0 * 1.0 / 8 * L;
        if (tol > 1) {
            if (chordSpan < 20 || std::abs(term) < 1e-6) return;
            ++judged;
            EXPECT_NEAR(got, exact, 0.2 * std::abs(term) + tableError + 1e-9) << what << " (second-order term " << term << ")";
        } else {
            EXPECT_NEAR(got, exact, 1e-6 + tableError) << what;
        }
    });
    EXPECT_GT(judged, 100) << "cells whose second-order term is large enough to judge";
}

TEST(CubicWalkKernel, WalksARunsCellsAsTheScalarWalkAndLeavesOutOnlyCellsBelowTheBound) {
    // The SIMD walk against walkVoxelCells over random runs of random rays: the same cells (indices
    // and corner base exactly, start and length within 1e-9 mm), lengths that add up to the run, and
    // of those only the cells whose byte is below the bound left out. Grids with one-voxel axes,
    // axis-parallel rays and rays through voxel centres (two planes crossed at once) included.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0, 1), slope(-1.5, 1.5);
    int ran = 0;
    for (cpu::SimdLevel level : simdLevelsToTest()) {
        if (level == cpu::SimdLevel::Scalar) continue;
        ++ran;
        const cpu::CubicWalkKernel walk = cpu::cubicWalkKernel(level);
        ASSERT_NE(walk.cells, nullptr);
        for (const std::array<int, 3> dims : {std::array<int, 3>{7, 5, 9}, {1, 6, 8}, {6, 1, 1}, {2, 2, 2}}) {
            Volume v;
            v.dims = dims;
            Field f;
            f.storage.assign(size_t(dims[0]) * dims[1] * dims[2], 0.0f);
            f.data = f.storage;
            const cpu::Grid g(f, v);
            std::vector<std::uint8_t> bytes(f.storage.size() + 3, 0);
            for (size_t i = 0; i < f.storage.size(); ++i) bytes[i] = std::uint8_t(unit(rng) * 256);
            cpu::CubicBatchTables t{};
            t.d = g.d;
            for (int d = 0; d < 3; ++d) {
                t.nTop[d] = dims[d] - 1;
                t.base[d] = std::max(0, dims[d] - 2);
            }
            t.stride[0] = 1;
            t.stride[1] = dims[0];
            t.stride[2] = dims[0] * dims[1];
            t.cellMax = bytes.data();
            for (int trial = 0; trial < 400; ++trial) {
                cpu::CubicRay r{};
                for (int d = 0; d < 3; ++d) {
                    r.o[d] = -0.5 + unit(rng) * dims[d];
                    r.dv[d] = trial % 5 == 0 && d == trial / 5 % 3 ? 0.0 : slope(rng);
                }
                if (trial % 7 == 0)  // through voxel centres, crossing two or three planes at once
                    for (int d = 0; d < 3; ++d) {
                        r.o[d] = std::floor(r.o[d] + 0.5);
                        r.dv[d] = r.dv[d] == 0 ? 0.0 : std::copysign(1.0, r.dv[d]);
                    }
                // The ray's span in the voxel box [−0.5, n − 0.5], and a run inside it.
                double lo = -1e9, hi = 1e9;
                for (int d = 0; d < 3; ++d) {
                    if (r.dv[d] == 0) continue;
                    const double a = (-0.5 - r.o[d]) / r.dv[d], b = (dims[d] - 0.5 - r.o[d]) / r.dv[d];
                    lo = std::max(lo, std::min(a, b));
                    hi = std::min(hi, std::max(a, b));
                }
                if (!(hi > lo) || hi - lo > 1e6) continue;
                const double ta = lo + unit(rng) * 0.3 * (hi - lo), tb = hi - unit(rng) * 0.3 * (hi - lo);
                struct Cell {
                    int ix, iy, iz, off;
                    double t, L;
                };
                std::vector<Cell> want;
                const Vec3 o{r.o[0], r.o[1], r.o[2]}, dv{r.dv[0], r.dv[1], r.dv[2]};
                cpu::walkVoxelCells(g, o, dv, ta, tb, [&](const float* p, double tStart, double L, auto&&, auto&& cellIndex) {
                    Cell c{0, 0, 0, int(p - g.d), tStart, L};
                    std::int32_t i, j, k;
                    cellIndex(i, j, k);
                    c.ix = i;
                    c.iy = j;
                    c.iz = k;
                    want.push_back(c);
                    return false;
                });
                for (const std::int32_t needed : {0, 128}) {
                    t.cellMaxNeeded = needed;
                    cpu::CubicBatch b{};
                    cpu::CubicMarch m{};
                    m.tol = 1;
                    m.tauStop = std::numeric_limits<double>::infinity();
                    ASSERT_FALSE(walk.cells(t, r, ta, tb, b, m));
                    ASSERT_EQ(m.cells, 0u) << "a run this short fills no batch";
                    std::vector<Cell> got;
                    double total = 0;
                    for (int i = 0; i < b.n; ++i) {
                        total += b.L[i];
                        if (b.L[i] > 1e-9) got.push_back({b.ix[i], b.iy[i], b.iz[i], b.off[i], b.t[i], b.L[i]});
                    }
                    std::sort(got.begin(), got.end(), [](const Cell& x, const Cell& y) { return x.t < y.t; });
                    std::vector<Cell> kept;
                    double keptLength = 0;
                    for (const Cell& c : want)
                        if (bytes[size_t(c.off)] >= needed) {
                            keptLength += c.L;
                            if (c.L > 1e-9) kept.push_back(c);
                        }
                    const std::string what = std::string(cpu::simdLevelName(level)) + " dims " + std::to_string(dims[0]) + "x" +
                                             std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " trial " + std::to_string(trial) +
                                             " bound " + std::to_string(needed);
                    EXPECT_NEAR(total, keptLength, 1e-9) << what;
                    ASSERT_EQ(got.size(), kept.size()) << what;
                    for (size_t i = 0; i < got.size(); ++i) {
                        EXPECT_EQ(got[i].ix, kept[i].ix) << what << " cell " << i;
                        EXPECT_EQ(got[i].iy, kept[i].iy) << what << " cell " << i;
                        EXPECT_EQ(got[i].iz, kept[i].iz) << what << " cell " << i;
                        EXPECT_EQ(got[i].off, kept[i].off) << what << " cell " << i;
                        EXPECT_NEAR(got[i].t, kept[i].t, 1e-9) << what << " cell " << i;
                        EXPECT_NEAR(got[i].L, kept[i].L, 1e-9) << what << " cell " << i;
                    }
                }
            }
        }
    }
    std::cout << "walks run: " << ran << " of 2\n";
}

TEST(CellMaxBytes, BoundEveryCellsCorners) {
    const auto v = test::noiseVolume();
    DerivedFields fields(v);
    const CellMaxBytes& b = fields.cellMaxBytes(Operand::Value);
    const auto& f = fields.field(Operand::Value).data;
    const auto n = v->dims;
    size_t tight = 0;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                float m = -1e30f;
                for (int c = 0; c < 8; ++c)
                    m = std::max(m, f[v->index(std::min(i + (c & 1), n[0] - 1), std::min(j + (c >> 1 & 1), n[1] - 1),
                                               std::min(k + (c >> 2), n[2] - 1))]);
                const int q = b.q[v->index(i, j, k)];
                ASSERT_GE(b.lo + double(q) * b.step, m) << i << "," << j << "," << k;
                EXPECT_GT(b.below(m), q - 4) << "the bound is within a few steps";
                tight += b.below(m) < q;
            }
    EXPECT_EQ(tight, f.size()) << "no cell whose maximum can pass is ever below the bound";
}

// The maximum along one pixel's ray over the voxel box, sampled every 1/1024 mm, both ends included.
double denseMaxAlongRay(const DerivedFields& fields, const Camera& cam, int px, int py, bool& hit) {
    const Volume& vol = fields.volume();
    const CameraRig rig(cam, vol);
    const Ray ray = rig.ray(px + 0.5, py + 0.5);
    const cpu::Grid g(fields.field(Operand::Value), vol);
    Vec3 o, dv;
    const Vec3 rel{ray.origin[0] - vol.origin_mm[0], ray.origin[1] - vol.origin_mm[1], ray.origin[2] - vol.origin_mm[2]};
    for (int d = 0; d < 3; ++d) {
        o[d] = cpu::dot(rel, vol.axis[d]) / vol.spacing_mm[d];
        dv[d] = cpu::dot(ray.dir, vol.axis[d]) / vol.spacing_mm[d];
    }
    double t0 = 0, t1 = 1e30;
    for (int d = 0; d < 3; ++d) {
        if (std::abs(dv[d]) < 1e-300) {
            if (o[d] < -0.5 || o[d] > vol.dims[d] - 0.5) t1 = -1;
            continue;
        }
        double a = (-0.5 - o[d]) / dv[d], b = (vol.dims[d] - 0.5 - o[d]) / dv[d];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
    }
    hit = t1 > t0;
    double m = -1e300;
    const int n = hit ? int((t1 - t0) * 1024) + 1 : 0;
    for (int i = 0; i <= n; ++i) {
        const double t = t0 + (t1 - t0) * i / std::max(1, n);
        m = std::max(m, double(g.sample(o[0] + t * dv[0], o[1] + t * dv[1], o[2] + t * dv[2])));
    }
    return m;
}

TEST(CpuRaycasterCubic, MaxIsTheExactMaximumAlongEachRay) {
    // Noise (scattered bright face voxels, anisotropic spacing) and the CT head, seen along the axes,
    // obliquely and in perspective: per pixel the dense maximum along the ray within what the dense
    // grid can miss, never below the 1/8-voxel sampled march (its samples are values on the ray).
    struct Case { std::shared_ptr<Volume> v; double az, el; Camera::Projection proj; };
    std::vector<Case> cases = {{test::noiseVolume(), 0, 0, Camera::Projection::Orthographic},
                               {test::noiseVolume(), 33, -21, Camera::Projection::Orthographic},
                               {test::noiseVolume(), 200, 47, Camera::Projection::Perspective}};
    if (std::filesystem::exists(kHead)) cases.push_back({head(), 30, 10, Camera::Projection::Orthographic});
    else ADD_FAILURE() << "shared data not found at " << kHead;
    const auto p = test::profile();
    CpuRaycaster rc;
    for (const Case& c : cases) {
        DerivedFields fields(c.v);
        const RenderTables t = bind(linearRamp(fields, Operand::Value, p), p, Operator::MaxValue, fields);
        Camera cam;
        cam.width = 96;
        cam.height = 80;
        cam.azimuth_deg = c.az;
        cam.elevation_deg = c.el;
        cam.projection = c.proj;
        RenderSettings cubic;
        cubic.cubic_cells = true;
        RenderSettings sampled;
        sampled.step_voxels = 1.0 / 8;
        const auto a = rc.render(fields, t, cam, cubic);
        const auto s = rc.render(fields, t, cam, sampled);
        const std::string what = std::to_string(c.v->dims[0]) + " az " + std::to_string(c.az) + " el " + std::to_string(c.el);
        EXPECT_EQ(a.hit, s.hit) << what;
        float below = 0;
        for (size_t i = 0; i < a.projected.data.size(); ++i)
            if (a.hit[i]) below = std::max(below, s.projected.data[i] - a.projected.data[i]);
        EXPECT_LT(below, 0.01f) << what << ": a sample above the exact maximum (HU)";
        double worst = 0;
        for (int y = 0; y < cam.height; y += 3)
            for (int x = 0; x < cam.width; x += 3) {
                bool hit = false;
                const double dense = denseMaxAlongRay(fields, cam, x, y, hit);
                const size_t i = size_t(y) * cam.width + x;
                ASSERT_EQ(bool(a.hit[i]), hit) << what << " pixel " << x << "," << y;
                if (!hit) continue;
                EXPECT_GT(double(a.projected.data[i]), dense - 0.01) << what << " pixel " << x << "," << y << ": a value on the ray above it";
                worst = std::max(worst, double(a.projected.data[i]) - dense);
            }
        // What sampling every 1/1024 mm can miss: half a sample's distance at the steepest slope a
        // trilinear field of this range and spacing has.
        const auto [lo, hi] = std::minmax_element(c.v->hu.begin(), c.v->hu.end());
        const double tol = double(*hi - *lo) / *std::min_element(c.v->spacing_mm.begin(), c.v->spacing_mm.end()) * std::sqrt(3.0) / 2048;
        EXPECT_LT(worst, tol) << what << " (HU, against the maximum sampled every 1/1024 mm)";
        EXPECT_EQ(nonFiniteCount(a.luminance), 0u) << what;
    }
}

// Restores the SIMD level renders use when a test ends, whatever it forced.
struct SimdLevelGuard {
    cpu::SimdLevel saved = cpu::activeSimdLevel();
    ~SimdLevelGuard() { cpu::forceSimdLevel(saved); }
};

// The max scenes: the noise volume (scattered bright face voxels, anisotropic spacing) and the CT
// head, the JND-linear ramp, along the axes, obliquely and in perspective, 96×80.
template <class Check>
void forEachMaxScene(Check&& check) {
    const auto p = test::profile();
    std::vector<std::pair<std::string, std::shared_ptr<Volume>>> volumes = {{"noise", test::noiseVolume()}};
    if (std::filesystem::exists(kHead)) volumes.push_back({"CT head", head()});
    else ADD_FAILURE() << "shared data not found at " << kHead;
    for (const auto& [name, v] : volumes) {
        DerivedFields fields(v);
        const RenderTables t = bind(linearRamp(fields, Operand::Value, p), p, Operator::MaxValue, fields);
        for (const auto& [az, el, proj] : {std::tuple{0.0, 0.0, Camera::Projection::Orthographic}, std::tuple{33.0, -21.0, Camera::Projection::Orthographic},
                                           std::tuple{200.0, 47.0, Camera::Projection::Perspective}, std::tuple{90.0, 10.0, Camera::Projection::Orthographic}}) {
            Camera cam;
            cam.width = 96;
            cam.height = 80;
            cam.azimuth_deg = az;
            cam.elevation_deg = el;
            cam.projection = proj;
            check(fields, t, cam, name + " az " + std::to_string(int(az)) + " el " + std::to_string(int(el)));
        }
    }
}

TEST(CpuRaycasterCubic, MaxOverTheSplitMarchsSamplesIsThatMarchsImage) {
    // The cubic march taking the split step march's samples (cubic_max_step_voxels) against that
    // march itself, at 1/8 voxel (the converged reference's sampling) and at 1/2, the scalar march and
    // every SIMD kernel the CPU runs: the same rays hit, and each pixel is the march's to float
    // rounding (0.01 HU, 0.01 JND; measured 2e-4 JND). The cubic's exact maximum is not: rays that
    // enter through a face where their maximum lies are sampled up to half a step inside it.
    const SimdLevelGuard guard;
    CpuRaycaster rc;
    double exactWorst = 0;
    forEachMaxScene([&](const DerivedFields& fields, const RenderTables& t, const Camera& cam, const std::string& scene) {
        for (const double step : {1.0 / 8, 0.5}) {
            RenderSettings split;
            split.step_voxels = step;
            const auto ref = rc.render(fields, t, cam, split);
            for (cpu::SimdLevel level : simdLevelsToTest()) {
                cpu::forceSimdLevel(level);
                RenderSettings cubic = fullQualitySettings(OperatorKind::Max);
                cubic.cubic_max_step_voxels = step;
                const auto got = rc.render(fields, t, cam, cubic);
                const std::string what = std::string(cpu::simdLevelName(level)) + " " + scene + " step " + std::to_string(step);
                ASSERT_EQ(got.hit, ref.hit) << what;
                float off = 0;
                for (size_t i = 0; i < got.projected.data.size(); ++i) off = std::max(off, std::abs(ref.projected.data[i] - got.projected.data[i]));
                EXPECT_LT(off, 0.01f) << what << " (HU)";
                const JndErrorStats e = compareInJnd(got.luminance, ref.luminance);
                EXPECT_LT(e.max, 0.01) << what;
                EXPECT_EQ(e.nonfinite, 0u) << what;
                EXPECT_LT(got.samples, ref.samples) << what << ": fewer cells looked into than samples taken";
                if (step == 1.0 / 8 && level == cpu::SimdLevel::Scalar) {
                    RenderSettings exact = cubic;
                    exact.cubic_max_step_voxels = 0;
                    exactWorst = std::max(exactWorst, compareInJnd(rc.render(fields, t, cam, exact).luminance, ref.luminance).max);
                }
            }
        }
    });
    EXPECT_GT(exactWorst, 2.0) << "the exact maximum is off the split march somewhere (the faces): this test could tell them apart";
}

// The DVR and sum scenes the cubic march is checked on: the noise volume and the CT head, DVR and
// the three sums (the bone TF over the value, the JND-linear ramp over the others), three views (the
// near-axial one crosses two planes a hair apart: pieces of almost no length), 96².
std::vector<std::pair<std::string, std::shared_ptr<Volume>>> noiseAndHead() {
    std::vector<std::pair<std::string, std::shared_ptr<Volume>>> volumes = {{"noise", test::noiseVolume()}};
    if (std::filesystem::exists(kHead)) volumes.push_back({"CT head", head()});
    else ADD_FAILURE() << "shared data not found at " << kHead;
    return volumes;
}

template <class Check>
void forEachDvrAndSumScene(Check&& check) {
    const auto p = test::profile();
    for (const auto& [name, v] : noiseAndHead()) {
        DerivedFields fields(v);
        for (Operator op : {Operator::Dvr, Operator::SumValue, Operator::SumGradient, Operator::SumProduct}) {
            const TransferFunction tf = operandOf(op) == Operand::Value ? boneTf(p.jndSteps()) : linearRamp(fields, operandOf(op), p);
            const RenderTables t = bind(tf, p, op, fields);
            for (const auto& [az, el] : {std::pair{30.0, 10.0}, std::pair{200.0, 10.0}, std::pair{0.01, 0.02}}) {
                Camera cam;
                cam.width = cam.height = 96;
                cam.azimuth_deg = az;
                cam.elevation_deg = el;
                check(fields, t, cam, name + " " + std::string(toString(op)) + " az " + std::to_string(az));
            }
        }
    }
}

TEST(CpuRaycasterCubic, DvrAndSumConvergeToTheFinePlainMarch) {
    // Against the plain march at 1/16 voxel, pre-integrated, split, no early termination (what the
    // bench's converged reference is, at twice its step): under 0.5 JND p99 and 3 JND max, from
    // fewer pieces than the fine march takes samples; the sums over value, gradient and product;
    // the scalar march and every SIMD kernel the CPU runs.
    const SimdLevelGuard guard;
    const std::vector<cpu::SimdLevel> levels = simdLevelsToTest();
    CpuRaycaster rc;
    forEachDvrAndSumScene([&](const DerivedFields& fields, const RenderTables& t, const Camera& cam, const std::string& scene) {
        RenderSettings fine;
        fine.step_voxels = 1.0 / 16;
        fine.early_termination = 0;
        RenderSettings cubic;
        cubic.cubic_cells = true;
        const auto a = rc.render(fields, t, cam, fine);
        EXPECT_GT(compareInJnd(a.luminance, Image(96, 96, 1, float(t.black_cd_m2))).max, 50) << scene << ": the image shows something";
        for (cpu::SimdLevel level : levels) {
            cpu::forceSimdLevel(level);
            const auto b = rc.render(fields, t, cam, cubic);
            const std::string what = std::string(cpu::simdLevelName(level)) + " " + scene;
            const JndErrorStats e = compareInJnd(b.luminance, a.luminance);
            EXPECT_LT(e.p99, 0.5) << what;
            EXPECT_LT(e.max, 3.0) << what;
            EXPECT_EQ(e.nonfinite, 0u) << what;
            EXPECT_LT(b.samples, a.samples) << what;
            // (A short piece must never turn the integral negative: below black is no luminance.)
            EXPECT_GE(*std::min_element(b.luminance.data.begin(), b.luminance.data.end()), float(t.black_cd_m2) * (1 - 1e-6f)) << what;
        }
    });
}

TEST(CpuRaycasterCubic, MacroCellsOfConstantIntegrandAreTakenWholeAsTheFineMarchSeesThem) {
    // The head phantom's homogeneous tissue under its automatic DVR TF: macro cells whose whole value
    // range lies where the integrand is constant (a quarter of them at this size) are taken as
    // q·length, no voxel cell walked. DVR and the sum over the value with that TF, the scalar march
    // and every SIMD kernel the CPU runs, against the plain march at 1/16 voxel: within 0.5 JND p99
    // and 3 JND max, as every cubic march.
    const SimdLevelGuard guard;
    const auto v = std::make_shared<Volume>(headPhantomVolume({96, 96, 40}, {200.0 / 96, 200.0 / 96, 160.0 / 40}));
    DerivedFields fields(v);
    const auto p = test::profile();
    const TransferFunction tf = dvrAutoTf(fields, p).tf;
    CpuRaycaster rc;
    for (Operator op : {Operator::Dvr, Operator::SumValue}) {
        const RenderTables t = bind(tf, p, op, fields);
        // The precondition: macro cells of one constant, non-zero integrand (as cpu_raycaster.cpp finds them).
        const MacroCells& M = fields.macroCells(Operand::Value);
        const IntegralTable& Q = t.quantity_integral;
        int flat = 0;
        for (size_t c = 0; c < M.min.size(); ++c) {
            const size_t i0 = size_t(std::clamp(std::floor((M.min[c] - Q.x0) / Q.dx), 0.0, double(Q.q.size() - 1)));
            const size_t i1 = size_t(std::clamp(std::ceil((M.max[c] - Q.x0) / Q.dx), 0.0, double(Q.q.size() - 1)));
            bool same = Q.q[i0] > 0;
            for (size_t i = i0; i <= i1 && same; ++i) same = Q.q[i] == Q.q[i0];
            flat += same;
        }
        EXPECT_GT(flat, int(M.min.size() / 10)) << toString(op) << ": macro cells of constant integrand to take whole";
        for (const auto& [az, el] : {std::pair{30.0, 10.0}, std::pair{200.0, 40.0}, std::pair{90.0, 0.0}}) {
            Camera cam;
            cam.width = cam.height = 96;
            cam.azimuth_deg = az;
            cam.elevation_deg = el;
            RenderSettings fine;
            fine.step_voxels = 1.0 / 16;
            fine.early_termination = 0;
            const auto a = rc.render(fields, t, cam, fine);
            for (cpu::SimdLevel level : simdLevelsToTest()) {
                cpu::forceSimdLevel(level);
                const auto b = rc.render(fields, t, cam, fullQualitySettings(kindOf(op)));
                const std::string what = std::string(cpu::simdLevelName(level)) + " " + toString(op) + " az " + std::to_string(int(az));
                EXPECT_PRED_FORMAT2(test::jndP99Below, compareInJnd(b.luminance, a.luminance), 0.5) << what;
                EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(b.luminance, a.luminance), 3.0) << what;
            }
        }
    }
}

TEST(CpuRaycasterCubic, EverySimdVariantTheCpuRunsMatchesTheScalarMarch) {
    // The batched kernels (AVX2, AVX-512) against the scalar cubic march, on the noise volume and the
    // CT head, for DVR and the three sums, from three views: within 0.05 JND p99 and 0.5 JND max (the
    // kernels sum in another order and take a batch's DVR tolerance at its first cell), never NaN;
    // and for max (both kinds of maximum) the same maxima.
    // A variant this CPU lacks is reported as not run, with the reason.
    const SimdLevelGuard guard;
    CpuRaycaster rc;
    RenderSettings cubic;
    cubic.cubic_cells = true;
    int ran = 0;
    for (cpu::SimdLevel level : simdLevelsToTest()) {
        if (level == cpu::SimdLevel::Scalar) continue;
        const std::string name = cpu::simdLevelName(level);
        EXPECT_NE(cpu::cubicBatchKernel(level), nullptr) << name;
        ++ran;
        int differing = 0;
        forEachDvrAndSumScene([&](const DerivedFields& fields, const RenderTables& t, const Camera& cam, const std::string& scene) {
            cpu::forceSimdLevel(cpu::SimdLevel::Scalar);
            const auto a = rc.render(fields, t, cam, cubic);
            cpu::forceSimdLevel(level);
            ASSERT_EQ(cpu::activeSimdLevel(), level);
            const auto b = rc.render(fields, t, cam, cubic);
            const std::string what = name + " " + scene;
            EXPECT_PRED_FORMAT2(test::jndP99Below, compareInJnd(b.luminance, a.luminance), 0.05) << what;
            EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(b.luminance, a.luminance), 0.5) << what;
            differing += a.luminance.data != b.luminance.data;
        });
        // The kernel ran: its sums, in another order, are not the scalar march's bit for bit (in
        // most images; a float image can round both alike).
        EXPECT_GT(differing, 0) << name << ": every image is the scalar march's, bit for bit";
        // Max, the exact maximum and the split march's samples at 1/8 voxel: the same maxima (the
        // kernel's cubic in another order of operations: within 1e-3 HU).
        forEachMaxScene([&](const DerivedFields& fields, const RenderTables& t, const Camera& cam, const std::string& scene) {
            for (const double step : {0.0, 1.0 / 8}) {
                RenderSettings s = fullQualitySettings(OperatorKind::Max);
                s.cubic_max_step_voxels = step;
                cpu::forceSimdLevel(cpu::SimdLevel::Scalar);
                const auto a = rc.render(fields, t, cam, s);
                cpu::forceSimdLevel(level);
                const auto b = rc.render(fields, t, cam, s);
                const std::string what = name + " max " + scene + " step " + std::to_string(step);
                ASSERT_EQ(a.hit, b.hit) << what;
                float worst = 0;
                for (size_t i = 0; i < a.projected.data.size(); ++i) worst = std::max(worst, std::abs(a.projected.data[i] - b.projected.data[i]));
                EXPECT_LT(worst, 1e-3f) << what << " (HU)";
                EXPECT_PRED_FORMAT2(test::jndMaxBelow, compareInJnd(b.luminance, a.luminance), 0.01) << what;
            }
        });
    }
    std::cout << "SIMD variants run: " << ran << " of 2\n";
    cpu::forceSimdLevel(cpu::SimdLevel::Scalar);
    EXPECT_EQ(cpu::activeSimdLevel(), cpu::SimdLevel::Scalar);
}

TEST(CpuRaycasterCubic, ScenesItDoesNotTakeRenderAsWithoutIt) {
    // Shading (and likewise chroma, context, padding) needs per-sample work the cubic march does not
    // do: those scenes take the step settings, bit for bit.
    const auto v = test::noiseVolume();
    DerivedFields fields(v);
    const auto p = test::profile();
    const RenderTables t = bind(boneTf(p.jndSteps()), p, Operator::Dvr, fields);
    Camera cam;
    cam.width = cam.height = 64;
    cam.azimuth_deg = 40;
    RenderSettings s;
    s.step_voxels = 0.5;
    s.shading.enabled = true;
    RenderSettings c = s;
    c.cubic_cells = true;
    CpuRaycaster rc;
    const auto a = rc.render(fields, t, cam, s);
    const auto b = rc.render(fields, t, cam, c);
    EXPECT_EQ(a.luminance.data, b.luminance.data);
}

}  // namespace
}  // namespace hdrvr
