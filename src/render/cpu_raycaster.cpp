#include "render/cpu_raycaster.h"
#include "render/shade_table.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "core/parallel.h"

#include <algorithm>
#include <bit>
#include <atomic>
#include <chrono>
#include <ctime>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>

namespace hdrvr {

namespace {

// The trilinear interpolation of the cell whose lower corner is p (offsets ox, oy, oz to the upper
// corners), at fractions fx, fy, fz.
HDRVR_HOT_INLINE float trilinear(const float* p, size_t ox, size_t oy, size_t oz, float fx, float fy, float fz) {
    const float c00 = p[0] + fx * (p[ox] - p[0]);
    const float c10 = p[oy] + fx * (p[oy + ox] - p[oy]);
    const float c01 = p[oz] + fx * (p[oz + ox] - p[oz]);
    const float c11 = p[oz + oy] + fx * (p[oz + oy + ox] - p[oz + oy]);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
}

struct Grid {
    const float* d = nullptr;
    double xmax = 0, ymax = 0, zmax = 0;  // n − 1 per axis
    int imax = 0, jmax = 0, kmax = 0;     // the last valid lower corner: max(0, n − 2)
    size_t sy = 1, sz = 1;
    size_t ox = 0, oy = 0, oz = 0;        // offsets to the upper corner (0 along an axis of one voxel)

    Grid(const Field& f, const Volume& v)
        : d(f.data.data()), xmax(v.dims[0] - 1), ymax(v.dims[1] - 1), zmax(v.dims[2] - 1),
          imax(std::max(0, v.dims[0] - 2)), jmax(std::max(0, v.dims[1] - 2)), kmax(std::max(0, v.dims[2] - 2)),
          sy(size_t(v.dims[0])), sz(size_t(v.dims[0]) * v.dims[1]), ox(v.dims[0] > 1 ? 1 : 0),
          oy(v.dims[1] > 1 ? sy : 0), oz(v.dims[2] > 1 ? sz : 0) {}

    // Trilinear, clamped to the voxel centres (clamp-to-edge beyond them). The lower corner is kept at
    // most n − 2, so the upper one always exists; at x = n − 1 the fraction is then 1 (the same value).
    HDRVR_HOT_INLINE float sample(double x, double y, double z) const {
        x = std::clamp(x, 0.0, xmax);
        y = std::clamp(y, 0.0, ymax);
        z = std::clamp(z, 0.0, zmax);
        const int i0 = std::min(int(x), imax), j0 = std::min(int(y), jmax), k0 = std::min(int(z), kmax);
        const float fx = float(x - i0), fy = float(y - j0), fz = float(z - k0);
        return trilinear(d + (size_t(k0) * sz + size_t(j0) * sy + size_t(i0)), ox, oy, oz, fx, fy, fz);
    }
};

// Trilinear samples at positions in 32.32 fixed point (a march steps them by integer additions; floor
// and fraction are a shift and a subtraction). at() needs positions in [0, n − 1) on every axis;
// clamped() takes any, clamped to [0, n − 1] (clamp to edge, as Grid::sample: the lower corner stays
// ≤ n − 2, where the fraction may then reach 1). Positions differ from the double ones by < 2⁻³² voxel.
struct FixedSampler {
    const float* d;
    size_t sy, sz, ox, oy, oz;
    std::int64_t iMax, jMax, kMax, xTop, yTop, zTop;
    explicit FixedSampler(const Grid& g)
        : d(g.d), sy(g.sy), sz(g.sz), ox(g.ox), oy(g.oy), oz(g.oz), iMax(g.imax), jMax(g.jmax), kMax(g.kmax),
          xTop(std::int64_t(g.xmax) << 32), yTop(std::int64_t(g.ymax) << 32), zTop(std::int64_t(g.zmax) << 32) {}
    HDRVR_HOT_INLINE float at(std::int64_t X, std::int64_t Y, std::int64_t Z) const {
        const std::int64_t i0 = std::min(X >> 32, iMax), j0 = std::min(Y >> 32, jMax), k0 = std::min(Z >> 32, kMax);
        constexpr float kInv = 1.0f / 4294967296.0f;
        const float fx = float(X - (i0 << 32)) * kInv, fy = float(Y - (j0 << 32)) * kInv, fz = float(Z - (k0 << 32)) * kInv;
        return trilinear(d + (size_t(k0) * sz + size_t(j0) * sy + size_t(i0)), ox, oy, oz, fx, fy, fz);
    }
    HDRVR_HOT_INLINE float clamped(std::int64_t X, std::int64_t Y, std::int64_t Z) const {
        return at(std::clamp(X, std::int64_t(0), xTop), std::clamp(Y, std::int64_t(0), yTop), std::clamp(Z, std::int64_t(0), zTop));
    }
};

// floor/ceil for |x| < 2⁶², inlined: without SSE4.1 (the Debian amd64 baseline) std::floor is a libm
// call, which the per-cell and per-ray bookkeeping paid for measurably.
inline double floorFast(double x) {
    const double f = double(static_cast<std::int64_t>(x));
    return f > x ? f - 1 : f;
}
inline double ceilFast(double x) {
    const double f = double(static_cast<std::int64_t>(x));
    return f < x ? f + 1 : f;
}

// 32.32 fixed point (positions in voxels; |v| < 2³¹).
inline std::int64_t toFixed(double v) { return static_cast<std::int64_t>(v * 4294967296.0); }

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

void sumToLuminance(const std::vector<double>& sumAcc, const RenderTables& t, RenderResult& out) {
    double scale = 1.0 / t.reference_mm;
    if (t.sum_normalization == SumNormalization::ImageMax) {
        const double top = *std::max_element(t.level.y.begin(), t.level.y.end());
        const double mx = sumAcc.empty() ? 0.0 : *std::max_element(sumAcc.begin(), sumAcc.end());
        scale = mx > 0 ? (t.luminanceAtLevel(top) - t.black_cd_m2) / mx : 0.0;
    }
    for (size_t i = 0; i < sumAcc.size(); ++i) {
        double L = t.black_cd_m2 + sumAcc[i] * scale;
        if (L > t.peak_cd_m2) {
            L = t.peak_cd_m2;
            ++out.clipped_pixels;
        }
        out.luminance.data[i] = static_cast<float>(L);
    }
}

RenderResult blankResult(int W, int H, const RenderTables& t, double step_mm) {
    RenderResult out;
    out.step_mm = step_mm;
    out.luminance = Image(W, H, 1, static_cast<float>(t.black_cd_m2));
    if (t.chroma) {
        out.a_star = Image(W, H, 1, 0.0f);
        out.b_star = Image(W, H, 1, 0.0f);
    }
    if (t.kind == OperatorKind::Max) {
        out.projected = Image(W, H, 1, 0.0f);
        out.hit.assign(size_t(W) * H, 0);
    }
    return out;
}

Image applyMaxTf(const RenderResult& r, const RenderTables& t) {
    Image out(r.projected.width, r.projected.height, 1, static_cast<float>(t.black_cd_m2));
    for (size_t i = 0; i < out.data.size(); ++i)
        if (i < r.hit.size() && r.hit[i])
            out.data[i] = static_cast<float>(t.luminanceAtLevel(t.level_tf(r.projected.data[i])));
    return out;
}

namespace {

// In place: d[c] = 0 for the cells that are 0, else the Chebyshev distance (in cells, capped at 255)
// to the nearest of them (255 where there is none). Two chamfer passes over the 26-neighbourhood with
// unit weights are exact for the L∞ metric.
void chebyshevDistance(std::vector<std::uint8_t>& d, const std::array<int, 3>& n) {
    auto idx = [&](int a, int b, int c) { return (size_t(c) * n[1] + b) * n[0] + a; };
    auto pass = [&](int sgn) {
        const int a0 = sgn > 0 ? 0 : n[0] - 1, b0 = sgn > 0 ? 0 : n[1] - 1, c0 = sgn > 0 ? 0 : n[2] - 1;
        for (int c = c0; c >= 0 && c < n[2]; c += sgn)
            for (int b = b0; b >= 0 && b < n[1]; b += sgn)
                for (int a = a0; a >= 0 && a < n[0]; a += sgn) {
                    int best = d[idx(a, b, c)];
                    if (best == 0) continue;
                    // The neighbours already visited in this pass: those before (a, b, c) in scan order.
                    for (int dc = -1; dc <= 0; ++dc)
                        for (int db = -1; db <= 1; ++db)
                            for (int da = -1; da <= 1; ++da) {
                                if (dc == 0 && (db > 0 || (db == 0 && da >= 0))) continue;
                                const int x = a + sgn * da, y = b + sgn * db, z = c + sgn * dc;
                                if (x < 0 || y < 0 || z < 0 || x >= n[0] || y >= n[1] || z >= n[2]) continue;
                                best = std::min(best, int(d[idx(x, y, z)]) + 1);
                            }
                    d[idx(a, b, c)] = std::uint8_t(std::min(best, 255));
                }
    };
    pass(+1);
    pass(-1);
}

// Everything a ray needs, bound once per render.
struct Scene {
    const DerivedFields* fields = nullptr;
    const RenderTables* t = nullptr;
    const Volume* vol = nullptr;
    const CameraRig* rig = nullptr;
    const Grid* g = nullptr;   // the operand
    const Grid* gv = nullptr;  // value field (shading normals)
    const Grid* gg = nullptr;  // gradient field (context)
    const ShadeTable* shade = nullptr;
    const MacroCells* mc = nullptr;               // null: no empty-space skipping
    // DVR/sum: per cell, the Chebyshev distance (in cells, ≤ 255) to the nearest cell with something
    // to integrate; 0 for those cells themselves.
    const std::vector<std::uint8_t>* emptyDist = nullptr;
    Vec3 inv{};         // 1 / spacing (mm⁻¹)
    double h = 1;       // step, mm of ray parameter
    double eps = 0;     // DVR early termination: transmittance
    double tauStop = 0; // … as optical depth, −ln eps (∞ when eps = 0)
    float maxMargin = 0;  // max: the neighbours' guess is lowered by this (operand units)
    std::vector<float> coarseMax;      // max: the maximum over kCoarse³ macro cells
    std::vector<float> cellCoarseMax;  // … per macro cell: the maximum of its coarse block
    std::array<int, 3> coarseCells{};
    bool pad = false, chroma = false, shading = false, context = false;
    bool stepMarch = false;  // DVR/sum, plain: step by samples (marchSteps) rather than cells
    Shading sh;
    RenderResult* out = nullptr;
    std::vector<double>* sumAcc = nullptr;
    // Asked before each row of a tile: false stops the tile (the render is being cancelled). Null: go on.
    const std::function<bool()>* keepGoing = nullptr;
};

struct Counters {
    std::uint64_t samples = 0, skipped = 0, retries = 0;
};

constexpr int kTile = 64;   // tile side in pixels (one work item)
constexpr int kCoarse = 4;  // max: macro cells per coarse block side

// What a march may skip, per macro cell: whether the cell can contribute (max: its maximum beats the
// bound; DVR/sum: the TF is not zero anywhere in it), and a box of cells [lo, lo + size) around it
// that the ray can leave in one jump (size 0: none). DVR/sum: at Chebyshev distance r + 1 ≥ 2 of the
// nearest cell with something to integrate, the centre of an empty cube of 2r + 1 cells. Max: the
// coarse block, when all of it is below the bound.
template <OperatorKind Kind>
struct CellSkip {
    const Scene& S;
    bool contributes(size_t ci, float bound) const {
        if constexpr (Kind == OperatorKind::Max) return S.mc->max[ci] > bound;
        else return (*S.emptyDist)[ci] == 0;
    }
    int box(size_t ci, const int c[3], int lo[3], float bound) const {
        if constexpr (Kind == OperatorKind::Max) {
            if (!(S.cellCoarseMax[ci] <= bound)) return 0;
            for (int d = 0; d < 3; ++d) lo[d] = c[d] / kCoarse * kCoarse;
            return kCoarse;
        } else {
            const int r = int((*S.emptyDist)[ci]) - 1;
            if (r < 1) return 0;
            for (int d = 0; d < 3; ++d) lo[d] = c[d] - r;
            return 2 * r + 1;
        }
    }
};

// The common cases as a function of their own, so that their state lives in registers: max, and
// DVR and sum with plain (midpoint) sampling and nothing but the operand (no chroma, shading,
// context); all without plane cuts or padding. Every one of them samples a step at its midpoint only,
// so only the steps whose midpoint lies in a cell that can contribute are taken: for max a cell whose
// maximum can beat the bound, for DVR/sum a cell where the TF is not zero. Cells are classified by ray
// parameter with rounding of ~1e-12 voxel, far inside the half-voxel margin of the cells' bounds; in
// cells away from the volume's faces samples step in fixed point without clamps. Empty runs are
// left in one jump: max, a coarse block below the bound; DVR/sum, the cube of empty cells the
// distance field gives. Returns the samples taken (and adds those skipped to `skipped`); max leaves
// maxX/hit, DVR the optical depth τ in `acc` (stopping once τ > tauStop), sum the line integral.
template <OperatorKind Kind>
std::uint64_t marchFast(const Scene& S, const Grid& g, const Vec3& o, const Vec3& dv, double t0, double t1,
                        std::int64_t nSeg, float guess, double& accOut, float& maxOut, bool& hitOut, std::uint64_t& skipped) {
    constexpr bool isMax = Kind == OperatorKind::Max, isDvr = Kind == OperatorKind::Dvr;
    const MacroCells& M = *S.mc;
    const CellSkip<Kind> skip{S};
    const Table1D& q = S.t->quantity;
    const double tauStop = S.tauStop;
    double acc = 0;
    bool done = false;
    const double B = M.block, invB = 1.0 / B, h = S.h, invH = 1.0 / S.h, inf = std::numeric_limits<double>::infinity();
    float maxX = -std::numeric_limits<float>::infinity(), bound = guess;
    bool hit = false;
    const std::int64_t nFull = nSeg - 1;  // steps 0 … nSeg − 2 are h long; the last one ends at t1
    const double tLastMid = 0.5 * (t0 + double(nSeg - 1) * h + t1);
    bool lastTaken = false;
    std::int64_t k = 0;  // the first full step not yet considered
    std::uint64_t taken = 0;
    // Per-ray constants of the cell walk.
    double invDv[3], tDelta[3];
    int dir[3], cIn[3];
    std::ptrdiff_t stride[3];
    const std::ptrdiff_t axisStride[3] = {1, M.cells[0], std::ptrdiff_t(M.cells[0]) * M.cells[1]};
    const int nDim[3] = {int(g.xmax) + 1, int(g.ymax) + 1, int(g.zmax) + 1};
    for (int d = 0; d < 3; ++d) {
        invDv[d] = 1.0 / dv[d];
        if (std::abs(dv[d]) < 1e-300) {
            dir[d] = 0;
            tDelta[d] = inf;
        } else {
            dir[d] = dv[d] > 0 ? 1 : -1;
            tDelta[d] = B * std::abs(invDv[d]);
        }
        stride[d] = dir[d] * axisStride[d];
        // Cells 1 … cIn whose positions [cB − 0.5, (c+1)B − 0.5), widened by the rounding, lie in
        // [0, n − 1): their samples need no clamp.
        cIn[d] = std::max(0, (nDim[d] - 1) / M.block - 1);
    }
    // Sample positions of the full steps in 32.32 fixed point: step k is at X0 + k·dX (the error
    // grows by < 2⁻³³ voxel a step).
    const double tm0 = t0 + 0.5 * h;
    const std::int64_t X0 = toFixed(o[0] + tm0 * dv[0]), Y0 = toFixed(o[1] + tm0 * dv[1]), Z0 = toFixed(o[2] + tm0 * dv[2]);
    const std::int64_t dX = toFixed(h * dv[0]), dY = toFixed(h * dv[1]), dZ = toFixed(h * dv[2]);
    const FixedSampler fs(g);
    int c[3];
    double tMax[3];
    std::ptrdiff_t ci = 0;
    auto enter = [&](double tt) {
        for (int d = 0; d < 3; ++d) {
            const double pe = o[d] + tt * dv[d];
            c[d] = std::clamp(static_cast<int>((pe + 0.5) * invB), 0, M.cells[d] - 1);
            tMax[d] = dir[d] == 0 ? inf : tt + ((dir[d] > 0 ? c[d] + 1 : c[d]) * B - 0.5 - pe) * invDv[d];
        }
        ci = std::ptrdiff_t(M.index(c[0], c[1], c[2]));
    };
    double tEnter = t0;
    enter(t0);
    for (;;) {
        const double txy = std::min(tMax[0], tMax[1]), tPlane = std::min(txy, tMax[2]);
        const int axis = tMax[2] < txy ? 2 : (tMax[1] < tMax[0] ? 1 : 0);
        if (skip.contributes(size_t(ci), bound)) {
            const double tExit = std::min(tPlane, t1);
            // The full steps whose midpoint t0 + (k + ½)·h lies in [tEnter, tExit).
            const std::int64_t kA = std::max(k, static_cast<std::int64_t>(ceilFast((tEnter - t0) * invH - 0.5)));
            const std::int64_t kB = std::min(nFull, static_cast<std::int64_t>(ceilFast((tExit - t0) * invH - 0.5)));
            if (kB > kA) {
                float m = maxX;
                double a = acc;
                std::int64_t X = X0 + kA * dX, Y = Y0 + kA * dY, Z = Z0 + kA * dZ;
                const bool interior = unsigned(c[0] - 1) < unsigned(cIn[0]) && unsigned(c[1] - 1) < unsigned(cIn[1]) &&
                                      unsigned(c[2] - 1) < unsigned(cIn[2]);
                std::int64_t kk = kA;
                auto run = [&](auto at) {
                    for (; kk < kB; ++kk, X += dX, Y += dY, Z += dZ) {
                        if constexpr (isMax) {
                            m = std::max(m, at());
                        } else {
                            a += q.at(at()) * h;
                            if (isDvr && a > tauStop) {
                                ++kk;
                                done = true;
                                break;
                            }
                        }
                    }
                };
                if (interior) run([&] { return fs.at(X, Y, Z); });
                else run([&] { return fs.clamped(X, Y, Z); });
                maxX = m;
                acc = a;
                hit = true;
                taken += std::uint64_t(kk - kA);
                k = kk;
                if (done) break;
            }
            if (!lastTaken && tLastMid >= tEnter && tLastMid < tExit) {
                const float xl = g.sample(o[0] + tLastMid * dv[0], o[1] + tLastMid * dv[1], o[2] + tLastMid * dv[2]);
                if constexpr (isMax) maxX = std::max(maxX, xl);
                else acc += q.at(xl) * (t1 - (t0 + double(nSeg - 1) * h));  // the last step ends at t1
                hit = true;
                ++taken;
                lastTaken = true;
            }
            if (isMax && hit) bound = std::max(bound, maxX);
        } else {
            int lo[3];
            const int size = skip.box(size_t(ci), c, lo, bound);
            if (size > 0) {
                double tJump = inf;
                int dJ = 0;
                for (int d = 0; d < 3; ++d) {
                    if (dir[d] == 0) continue;
                    const double tb = ((dir[d] > 0 ? lo[d] + size : lo[d]) * B - 0.5 - o[d]) * invDv[d];
                    if (tb < tJump) {
                        tJump = tb;
                        dJ = d;
                    }
                }
                tJump += 1e-6 * std::abs(invDv[dJ]);  // past the face, whatever the rounding
                if (!(tJump < t1)) break;
                if (tJump > tPlane) {
                    tEnter = tJump;
                    enter(tJump);
                    continue;
                }
            }
        }
        if (!(tPlane < t1)) break;
        tEnter = tPlane;
        c[axis] += dir[axis];
        if (unsigned(c[axis]) >= unsigned(M.cells[axis])) break;
        ci += stride[axis];
        tMax[axis] = tPlane + tDelta[axis];
    }
    maxOut = maxX;
    hitOut = hit;
    accOut = acc;
    skipped += std::uint64_t(nSeg) - std::min<std::uint64_t>(taken, std::uint64_t(nSeg));
    return taken;
}

// The same operators as marchFast, stepping by samples rather than cells: with steps of a quarter cell
// or more (the coarse settings, where a cell holds a few samples) the cell of each midpoint is cheaper
// to find from its fixed-point position (shifts) than by walking the cells. A midpoint in a cell that
// cannot contribute is not sampled (the cell's min/max bound its samples). Jumps: DVR/sum, from a
// cell at Chebyshev distance r + 1 ≥ 2 of the nearest one with something to integrate, out of the
// empty cube of 2r + 1 cells around it; max, out of a coarse block below the bound. Needs macro
// cells of 2^s voxels. Returns and leaves what marchFast does.
template <OperatorKind Kind>
std::uint64_t marchSteps(const Scene& S, const Grid& g, const Vec3& o, const Vec3& dv, double t0, double t1,
                         std::int64_t nSeg, float guess, double& accOut, float& maxOut, bool& hitOut, std::uint64_t& skipped) {
    constexpr bool isMax = Kind == OperatorKind::Max, isDvr = Kind == OperatorKind::Dvr;
    const MacroCells& M = *S.mc;
    const Table1D& q = S.t->quantity;
    const double B = M.block, h = S.h, invH = 1.0 / S.h, tauStop = S.tauStop, inf = std::numeric_limits<double>::infinity();
    const int shift = 32 + std::countr_zero(unsigned(M.block));
    const int nx = M.cells[0], ny = M.cells[1], nz = M.cells[2];
    const FixedSampler fs(g);
    const double tm0 = t0 + 0.5 * h;
    const std::int64_t X0 = toFixed(o[0] + tm0 * dv[0]), Y0 = toFixed(o[1] + tm0 * dv[1]), Z0 = toFixed(o[2] + tm0 * dv[2]);
    const std::int64_t dX = toFixed(h * dv[0]), dY = toFixed(h * dv[1]), dZ = toFixed(h * dv[2]);
    constexpr std::int64_t kHalf = std::int64_t(1) << 31;  // 0.5 voxel: cell c holds [cB − 0.5, (c+1)B − 0.5)
    // The cell of a position (clamped: rounding may put a face sample a hair outside).
    auto cellOf = [&](std::int64_t X, std::int64_t Y, std::int64_t Z, int c[3]) {
        c[0] = std::clamp(int((X + kHalf) >> shift), 0, nx - 1);
        c[1] = std::clamp(int((Y + kHalf) >> shift), 0, ny - 1);
        c[2] = std::clamp(int((Z + kHalf) >> shift), 0, nz - 1);
        return (size_t(c[2]) * size_t(ny) + size_t(c[1])) * size_t(nx) + size_t(c[0]);
    };
    double acc = 0;
    float maxX = -std::numeric_limits<float>::infinity(), bound = guess;
    bool hit = false, done = false;
    std::uint64_t taken = 0;
    const CellSkip<Kind> skip{S};
    auto take = [&](float x, double ds) {
        if constexpr (isMax) {
            maxX = std::max(maxX, x);
            bound = std::max(bound, maxX);
        } else {
            acc += q.at(x) * ds;
        }
        hit = true;
        ++taken;
    };
    const std::int64_t nFull = nSeg - 1;  // steps 0 … nSeg − 2 are h long; the last one ends at t1
    std::int64_t X = X0, Y = Y0, Z = Z0;
    for (std::int64_t k = 0; k < nFull;) {
        int c[3], lo[3];
        const size_t ci = cellOf(X, Y, Z, c);
        if (skip.contributes(ci, bound)) {
            take(fs.clamped(X, Y, Z), h);
            if (isDvr && acc > tauStop) {
                done = true;
                break;
            }
        } else if (const int size = skip.box(ci, c, lo, bound); size > 0) {
            double tJump = inf;
            for (int d = 0; d < 3; ++d) {
                if (std::abs(dv[d]) < 1e-300) continue;
                tJump = std::min(tJump, ((dv[d] > 0 ? lo[d] + size : lo[d]) * B - 0.5 - o[d]) / dv[d]);
            }
            // The first step whose midpoint is past the box (a midpoint on its face is tested again).
            const std::int64_t kNext = static_cast<std::int64_t>(ceilFast(std::min((tJump - t0) * invH - 0.5, double(nFull))));
            if (kNext > k + 1) {
                k = std::min(kNext, nFull);
                X = X0 + k * dX;
                Y = Y0 + k * dY;
                Z = Z0 + k * dZ;
                continue;
            }
        }
        ++k;
        X += dX;
        Y += dY;
        Z += dZ;
    }
    if (!done) {  // the last step, [t0 + (nSeg − 1)·h, t1], at its own midpoint and length
        const double a = t0 + double(nSeg - 1) * h, tm = 0.5 * (a + t1);
        const std::int64_t XL = toFixed(o[0] + tm * dv[0]), YL = toFixed(o[1] + tm * dv[1]), ZL = toFixed(o[2] + tm * dv[2]);
        int c[3];
        if (skip.contributes(cellOf(XL, YL, ZL, c), bound)) take(fs.clamped(XL, YL, ZL), t1 - a);
    }
    accOut = acc;
    maxOut = maxX;
    hitOut = hit;
    skipped += std::uint64_t(nSeg) - std::min<std::uint64_t>(taken, std::uint64_t(nSeg));
    return taken;
}

// One tile of rays (tiles, not rows: neighbouring rays then read the same cache lines of the volume).
// Rich = per-sample work beyond the operand (chroma, shading, context): the DVR
// integral then keeps the transmittance T per step; otherwise DVR only needs the optical depth
// τ = Σ σ·Δs, since Σ_k T_k α_k = 1 − Π_k (1 − α_k) = 1 − e^(−τ) exactly (the emission is one colour), so
// no exponential is taken per sample.
template <OperatorKind Kind, bool Preint, bool Split, bool Rich>
void castTile(const Scene& S, int x0, int y0, int x1, int y1, Counters& n) {
    constexpr bool isDvr = Kind == OperatorKind::Dvr, isSum = Kind == OperatorKind::Sum, isMax = Kind == OperatorKind::Max;
    const RenderTables& t = *S.t;
    const Volume& vol = *S.vol;
    const Grid& g = *S.g;
    RenderResult& out = *S.out;
    const int W = out.luminance.width;
    const double h = S.h, invH = 1.0 / S.h, inf = std::numeric_limits<double>::infinity();
    // Max: the previous row's and this row's ray maxima within the tile (−∞ where no hit).
    std::array<float, kTile> rowA, rowB;
    float* maxRow = rowA.data();
    float* maxRowAbove = rowB.data();
    for (int y = y0; y < y1 && (!S.keepGoing || (*S.keepGoing)()); ++y, std::swap(maxRow, maxRowAbove))
    for (int x = x0; x < x1; ++x) {
        const Ray ray = S.rig->ray(x + 0.5, y + 0.5);
        // World → voxel coordinates: p_vox[d] = dot(p − origin, axis_d) / spacing_d.
        Vec3 o, dv;
        const Vec3 rel{ray.origin[0] - vol.origin_mm[0], ray.origin[1] - vol.origin_mm[1], ray.origin[2] - vol.origin_mm[2]};
        for (int d = 0; d < 3; ++d) {
            o[d] = dot(rel, vol.axis[d]) * S.inv[d];
            dv[d] = dot(ray.dir, vol.axis[d]) * S.inv[d];
        }
        // Slab intersection with the voxel box [−0.5, n − 0.5].
        double t0 = 0, t1 = inf;
        bool miss = false;
        for (int d = 0; d < 3 && !miss; ++d) {
            const double lo = -0.5, hi = vol.dims[d] - 0.5;
            if (std::abs(dv[d]) < 1e-300) {
                if (o[d] < lo || o[d] > hi) miss = true;
                continue;
            }
            double ta = (lo - o[d]) / dv[d], tb = (hi - o[d]) / dv[d];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        if (miss || !(t1 > t0)) {
            maxRow[x - x0] = -std::numeric_limits<float>::infinity();  // no hit: no guess for the next rays
            continue;
        }
        auto pos = [&](double tt, Vec3& p) {
            for (int d = 0; d < 3; ++d) p[d] = o[d] + tt * dv[d];
        };
        auto sampleAt = [&](const Grid& grid, double tt) {
            return grid.sample(o[0] + tt * dv[0], o[1] + tt * dv[1], o[2] + tt * dv[2]);
        };
        auto padAt = [&](double tt) {
            return S.pad && S.fields->isPaddingAt(o[0] + tt * dv[0], o[1] + tt * dv[1], o[2] + tt * dv[2]);
        };
        auto shadeAt = [&](double tt, double lvl) -> double {
            Vec3 p, nrm{0, 0, 0};
            pos(tt, p);
            for (int d = 0; d < 3; ++d) {
                Vec3 a = p, b = p;
                a[d] -= 1;
                b[d] += 1;
                const double gd = (double(S.gv->sample(b[0], b[1], b[2])) - S.gv->sample(a[0], a[1], a[2])) * 0.5 * S.inv[d];
                for (int e = 0; e < 3; ++e) nrm[e] += gd * vol.axis[d][e];
            }
            const double len = std::sqrt(dot(nrm, nrm));
            if (!(len > 0)) return 1.0;
            const double nl = std::abs(dot(nrm, ray.dir)) / len;
            const double f = std::min(1.0, S.sh.ambient + S.sh.diffuse * nl + S.sh.specular * std::pow(nl, S.sh.shininess));
            return S.shade->at(lvl, f);
        };

        const std::int64_t nSeg = std::max<std::int64_t>(1, static_cast<std::int64_t>(ceilFast((t1 - t0) * invH - 1e-9)));
        double acc = 0;               // DVR (not Rich): optical depth τ; sum: the line integral
        double T = 1, I = 0;          // DVR, Rich: transmittance and emission
        double wsum = 0, wa = 0, wb = 0;  // chroma weights
        float maxX = -std::numeric_limits<float>::infinity();
        bool hit = false, haveFront = false;
        float xf = 0;
        double Ff = 0;  // pre-integration: the antiderivative at the front sample
        // Trilinear interpolation is only C0 across the planes through voxel centres (integer
        // coordinates): with Split every step is cut there, so each piece lies in one cell, where the
        // field along the ray is a smooth cubic.
        double tNext[3] = {inf, inf, inf}, tStep[3] = {inf, inf, inf};
        auto syncPlanes = [&](double tt) {
            for (int d = 0; d < 3; ++d) {
                if (std::abs(dv[d]) < 1e-12 || vol.dims[d] == 1) continue;
                const double pd = o[d] + tt * dv[d];
                const double next = dv[d] > 0 ? floorFast(pd) + 1 : ceilFast(pd) - 1;
                tNext[d] = tt + (next - pd) / dv[d];
                tStep[d] = 1.0 / std::abs(dv[d]);
            }
        };
        // One piece [a, b]: returns true when the ray terminates early.
        auto piece = [&](double a, double b, bool planeAtB) -> bool {
            const double ds = b - a, mid = 0.5 * (a + b);
            ++n.samples;
            const bool pad = padAt(mid);
            if constexpr (isMax) {
                if (!pad) {
                    float xv = sampleAt(g, mid);
                    if (Split && planeAtB) {  // the kink itself: where a maximum between cells sits
                        xv = std::max(xv, sampleAt(g, b));
                        ++n.samples;
                    }
                    if (!hit || xv > maxX) maxX = xv;
                    hit = true;
                }
                return false;
            } else {
                double q = 0, qa = 0, qb = 0, xmid = 0;
                if constexpr (Preint) {
                    if (!haveFront) {
                        xf = sampleAt(g, a);
                        Ff = t.quantity_integral.at(xf);
                    }
                    const float xb = sampleAt(g, b);
                    const double Fb = t.quantity_integral.at(xb);
                    if (!pad) {
                        q = t.quantity_integral.mean(xf, Ff, xb, Fb);
                        if (Rich && S.chroma && q > 0) {
                            qa = t.qa_integral.mean(xf, xb) / q;
                            qb = t.qb_integral.mean(xf, xb) / q;
                        }
                        xmid = 0.5 * (double(xf) + xb);
                    }
                    xf = xb;
                    Ff = Fb;
                    haveFront = true;
                } else if (!pad) {
                    xmid = sampleAt(g, mid);
                    q = t.quantity.at(xmid);
                    if (Rich && S.context && !(q > 0)) q = t.context_quantity.at(sampleAt(*S.gg, mid));
                    if (Rich && S.chroma) {
                        qa = t.a_star.at(xmid);
                        qb = t.b_star.at(xmid);
                    }
                }
                if constexpr (!Rich) {
                    acc += q * ds;
                    return isDvr && acc > S.tauStop;
                } else {
                    if (!(q > 0)) return false;
                    const double m = S.shading ? shadeAt(mid, t.level.at(xmid)) : 1.0;
                    const double alpha = isDvr ? -std::expm1(-q * ds) : 0.0;  // exact for any Δs
                    const double wgt = isDvr ? T * alpha * m : q * ds * m;
                    if (isDvr) {
                        I += wgt;
                        T *= 1.0 - alpha;
                    } else {
                        acc += wgt;
                    }
                    if (S.chroma) {
                        wsum += wgt;
                        wa += wgt * qa;
                        wb += wgt * qb;
                    }
                    return isDvr && T < S.eps;
                }
            }
        };
        // Step k = [t0 + k·h, min(t0 + (k+1)·h, t1)], cut at the voxel-centre planes with Split.
        // Steps kFrom … kTo − 1, all of length h, no padding, no cuts, nothing but the operand: the
        // same arithmetic as piece(), without its per-sample branches. Leaves k = where it stopped.
        auto uniformSteps = [&](std::int64_t& k, std::int64_t kTo) -> bool {
            const std::int64_t kFrom = k;
            n.samples += std::uint64_t(kTo - kFrom);
            const double tm = t0 + (double(kFrom) + 0.5) * h;
            double px = o[0] + tm * dv[0], py = o[1] + tm * dv[1], pz = o[2] + tm * dv[2];
            const double sx = h * dv[0], sy = h * dv[1], sz = h * dv[2];
            if constexpr (isMax) {
                float m = maxX;
                for (std::int64_t kk = kFrom; kk < kTo; ++kk, px += sx, py += sy, pz += sz) m = std::max(m, g.sample(px, py, pz));
                maxX = m;
                hit = true;
                k = kTo;
                return false;
            } else {
                if constexpr (Preint) {
                    px += 0.5 * sx;  // the back end of each step
                    py += 0.5 * sy;
                    pz += 0.5 * sz;
                    if (!haveFront) {
                        xf = sampleAt(g, t0 + double(kFrom) * h);
                        Ff = t.quantity_integral.at(xf);
                        haveFront = true;
                    }
                }
                for (std::int64_t kk = kFrom; kk < kTo; ++kk, px += sx, py += sy, pz += sz) {
                    double q;
                    if constexpr (Preint) {
                        const float xb = g.sample(px, py, pz);
                        const double Fb = t.quantity_integral.at(xb);
                        q = t.quantity_integral.mean(xf, Ff, xb, Fb);
                        xf = xb;
                        Ff = Fb;
                    } else {
                        q = t.quantity.at(g.sample(px, py, pz));
                    }
                    acc += q * h;
                    if (isDvr && acc > S.tauStop) {
                        n.samples -= std::uint64_t(kTo - kk - 1);
                        k = kk + 1;
                        return true;
                    }
                }
                k = kTo;
                return false;
            }
        };
        auto step = [&](std::int64_t k) -> bool {
            const double ta = t0 + double(k) * h, tb = std::min(t0 + double(k + 1) * h, t1);
            double a = ta;
            if constexpr (Split) {
                for (;;) {
                    int axis = 0;
                    if (tNext[1] < tNext[axis]) axis = 1;
                    if (tNext[2] < tNext[axis]) axis = 2;
                    if (!(tNext[axis] < tb - 1e-9 * h)) break;
                    const double b = std::max(a, tNext[axis]);
                    tNext[axis] += tStep[axis];
                    if (b - a > 1e-9 * h) {
                        if (piece(a, b, true)) return true;
                    } else if constexpr (isMax) {
                        // A crossing on the step boundary (every one, in axis-aligned views): no
                        // piece before it, but its kink sample still counts.
                        ++n.samples;
                        if (!padAt(b)) {
                            const float xv = sampleAt(g, b);
                            if (!hit || xv > maxX) maxX = xv;
                            hit = true;
                        }
                    }
                    a = b;
                }
            }
            return piece(a, tb, false);
        };

        // March the ray. Max: cells whose maximum is ≤ `guess` are skipped too; the result is exact
        // whenever it comes out above the guess (the true maximum lies in a cell whose max ≥ it).
        auto march = [&](float guess) {
            acc = 0;
            T = 1;
            I = 0;
            wsum = wa = wb = 0;
            maxX = -std::numeric_limits<float>::infinity();
            hit = haveFront = false;
            if constexpr (Split) syncPlanes(t0);
            std::int64_t k = 0;
            bool done = false;
            if (!S.mc) {
                for (; k < nSeg && !done; ++k) done = step(k);
            } else {
                // Empty-space skipping: walk the macro cells along the ray (a 3D DDA, Amanatides & Woo
                // 1987); every step that overlaps a cell with something to integrate is evaluated whole, so
                // the image is the one without skipping (a skipped step lies in empty cells only, and a
                // cell's min/max include the voxels its trilinear samples read).
                // DVR/sum also jump across runs of empty cells: a cell at Chebyshev distance r + 1 from the
                // nearest non-empty cell is the centre of an empty cube of 2r + 1 cells, which the ray leaves
                // at a point computed directly (distance-field skipping, as in Cohen & Sheffer 1994).
                const MacroCells& M = *S.mc;
                const double B = M.block, invB = 1.0 / B;
                // Cell bookkeeping only decides what is skipped (conservatively, with the cells' one-voxel
                // border), never where samples are: reciprocals are fine here.
                const double invDv[3] = {1.0 / dv[0], 1.0 / dv[1], 1.0 / dv[2]};
                int c[3], dir[3];
                double tMaxC[3], tDeltaC[3];
                auto enter = [&](double tt) {  // the cell holding the ray at tt, and where it leaves it
                    for (int d = 0; d < 3; ++d) {
                        const double pe = o[d] + tt * dv[d];
                        // Truncation is the floor here: pe ≥ −0.5 inside the box (and the clamp catches rounding).
                        c[d] = std::clamp(static_cast<int>((pe + 0.5) * invB), 0, M.cells[d] - 1);
                        if (std::abs(dv[d]) < 1e-300) {
                            dir[d] = 0;
                            tMaxC[d] = tDeltaC[d] = inf;
                        } else {
                            dir[d] = dv[d] > 0 ? 1 : -1;
                            const double plane = (dv[d] > 0 ? c[d] + 1 : c[d]) * B - 0.5;
                            tMaxC[d] = tt + (plane - pe) * invDv[d];
                            tDeltaC[d] = B * std::abs(invDv[d]);
                        }
                    }
                };
                enter(t0);
                double tEnter = t0;
                for (;;) {
                    // The axis whose cell plane comes first, and where: selected without branches (it is
                    // random) and without a load that depends on the selection.
                    const double txy = std::min(tMaxC[0], tMaxC[1]), tPlane = std::min(txy, tMaxC[2]);
                    const int axis = tMaxC[2] < txy ? 2 : (tMaxC[1] < tMaxC[0] ? 1 : 0);
                    const double tExit = std::min(tPlane, t1);
                    const size_t ci = M.index(c[0], c[1], c[2]);
                    // A box of empty cells [lo, hi) around the current one, if there is one: DVR/sum, the
                    // cube the distance field gives; max, the coarse block when its maximum is below the
                    // bound. The ray leaves it in one jump.
                    int lo[3], hi[3];
                    bool box = false;
                    if constexpr (!isMax) {
                        const int r = int((*S.emptyDist)[ci]) - 1;
                        box = r >= 1;
                        for (int d = 0; d < 3; ++d) {
                            lo[d] = c[d] - r;
                            hi[d] = c[d] + r + 1;
                        }
                    } else {
                        const float bound = hit ? std::max(maxX, guess) : guess;
                        for (int d = 0; d < 3; ++d) {
                            lo[d] = c[d] / kCoarse * kCoarse;
                            hi[d] = lo[d] + kCoarse;
                        }
                        box = S.coarseMax[(size_t(lo[2] / kCoarse) * S.coarseCells[1] + lo[1] / kCoarse) * S.coarseCells[0] +
                                          lo[0] / kCoarse] <= bound;
                    }
                    if (box) {
                        double tJump = inf;
                        int dJ = 0;
                        for (int d = 0; d < 3; ++d) {
                            if (dir[d] == 0) continue;
                            const double tb = ((dir[d] > 0 ? hi[d] : lo[d]) * B - 0.5 - o[d]) * invDv[d];
                            if (tb < tJump) {
                                tJump = tb;
                                dJ = d;
                            }
                        }
                        // Land 1e-6 voxel past the box's face, so that the cell found there is outside
                        // it whatever the rounding (else the ray could jump to the same face forever).
                        tJump += 1e-6 * std::abs(invDv[dJ]);
                        if (!(tJump < t1)) break;
                        if (tJump > tExit && tJump > tEnter) {
                            tEnter = tJump;
                            enter(tJump);
                            continue;
                        }
                    }
                    const bool empty = isMax ? ((hit && M.max[ci] <= maxX) || M.max[ci] <= guess) : (*S.emptyDist)[ci] != 0;
                    if (!empty) {
                        // (Truncation = floor for tEnter ≥ t0; the max() catches rounding below t0.)
                        const auto kIn = std::max<std::int64_t>(0, static_cast<std::int64_t>((tEnter - t0) * invH));
                        if (kIn > k) {
                            n.skipped += std::uint64_t(std::min(kIn, nSeg) - k);
                            k = kIn;
                            haveFront = false;
                            if constexpr (Split) syncPlanes(t0 + double(k) * h);
                        }
                        if constexpr (!Split && !Rich) {
                            if (!S.pad) {
                                // The full-length steps that start in this cell, in one tight loop.
                                std::int64_t kTo = std::min<std::int64_t>(nSeg - 1, static_cast<std::int64_t>((tExit - t0) * invH) + 1);
                                while (kTo > k && !(t0 + double(kTo - 1) * h < tExit)) --kTo;
                                if (kTo > k) done = uniformSteps(k, kTo);
                            }
                        }
                        for (; !done && k < nSeg && t0 + double(k) * h < tExit;) {
                            done = step(k++);
                            if (done) break;
                        }
                    }
                    if (done || k >= nSeg || !(tPlane < t1)) break;
                    tEnter = tPlane;
                    c[axis] += dir[axis];
                    if (c[axis] < 0 || c[axis] >= M.cells[axis]) break;
                    tMaxC[axis] = tPlane + tDeltaC[axis];
                }
                if (!done && k < nSeg) n.skipped += std::uint64_t(nSeg - k);
            }
        };
        // The common cases take a march of their own (marchFast, or marchSteps for coarse steps).
        const bool fast = !Split && !Rich && !Preint && S.mc && !S.pad;
        auto run = [&](float guess) {
            if (fast && S.stepMarch) n.samples += marchSteps<Kind>(S, g, o, dv, t0, t1, nSeg, guess, acc, maxX, hit, n.skipped);
            else if (fast) n.samples += marchFast<Kind>(S, g, o, dv, t0, t1, nSeg, guess, acc, maxX, hit, n.skipped);
            else march(guess);
        };
        if constexpr (isMax) {
            // The neighbours' maxima (left and above, within the tile, those whose rays hit the
            // volume) less a margin are a good guess: most cells then fall below it and are skipped.
            // If the ray's maximum is not above the guess, march again with a lower one, then with none.
            const float none = -std::numeric_limits<float>::infinity(), top = std::numeric_limits<float>::infinity();
            const float left = x > x0 && maxRow[x - x0 - 1] > none ? maxRow[x - x0 - 1] : top;
            const float above = y > y0 && maxRowAbove[x - x0] > none ? maxRowAbove[x - x0] : top;
            const float guess = S.mc && std::min(left, above) < top ? std::min(left, above) - S.maxMargin : none;
            run(guess);
            if (guess > none && !(hit && maxX > guess)) {
                // Most misses are near ones (the edge of a bone): 5 margins lower usually holds.
                ++n.retries;
                const float lower = guess - 5 * S.maxMargin;
                run(lower);
                if (!(hit && maxX > lower)) run(none);
            }
            maxRow[x - x0] = hit ? maxX : -std::numeric_limits<float>::infinity();
        } else {
            run(-std::numeric_limits<float>::infinity());  // (no guess: DVR and sum skip by the TF alone)
        }

        const size_t pix = size_t(y) * W + x;
        if constexpr (isDvr) {
            if constexpr (!Rich) I = -std::expm1(-acc);
            out.luminance.data[pix] = static_cast<float>(t.black_cd_m2 + t.above_black_cd_m2 * I);
        } else if constexpr (isSum) {
            (*S.sumAcc)[pix] = acc;
        } else {
            out.hit[pix] = hit;
            out.projected.data[pix] = hit ? maxX : 0.0f;
            if (hit) {
                const double lvl = t.level_tf(maxX);
                out.luminance.data[pix] = static_cast<float>(t.luminanceAtLevel(lvl));
                if (S.chroma) {
                    out.a_star.data[pix] = static_cast<float>(t.a_star.at(maxX));
                    out.b_star.data[pix] = static_cast<float>(t.b_star.at(maxX));
                }
            }
        }
        if (!isMax && S.chroma && wsum > 0) {
            out.a_star.data[pix] = static_cast<float>(wa / wsum);
            out.b_star.data[pix] = static_cast<float>(wb / wsum);
        }
    }
}

using TileCaster = void (*)(const Scene&, int, int, int, int, Counters&);

template <OperatorKind Kind, bool Preint, bool Split>
TileCaster pickRich(bool rich) {
    return rich ? &castTile<Kind, Preint, Split, true> : &castTile<Kind, Preint, Split, false>;
}

template <OperatorKind Kind>
TileCaster pickCaster(bool preint, bool split, bool rich) {
    if constexpr (Kind == OperatorKind::Max) {
        return split ? &castTile<Kind, false, true, false> : &castTile<Kind, false, false, false>;
    } else {
        if (preint) return split ? pickRich<Kind, true, true>(rich) : pickRich<Kind, true, false>(rich);
        return split ? pickRich<Kind, false, true>(rich) : pickRich<Kind, false, false>(rich);
    }
}

}  // namespace

RenderResult CpuRaycaster::render(const DerivedFields& fields, const RenderTables& t, const Camera& camera,
                                  const RenderSettings& s) {
    checkRenderSettings(s, camera, fields.volume());
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpuStart = std::clock();
    const Volume& vol = fields.volume();
    const CameraRig rig(camera, vol);

    const bool isSum = t.kind == OperatorKind::Sum, isMax = t.kind == OperatorKind::Max;
    Scene S;
    S.fields = &fields;
    S.t = &t;
    S.vol = &vol;
    S.rig = &rig;
    S.shading = s.shading.enabled && !isMax;
    S.context = t.context && !isMax;
    S.chroma = t.chroma;
    S.pad = fields.hasPadding();
    S.sh = s.shading;
    const bool preint = s.preintegrate && !isMax && !S.context;

    const Grid g(fields.field(t.operand), vol);
    S.g = &g;
    std::optional<Grid> valueGrid, gradGrid;
    if (S.shading) S.gv = &valueGrid.emplace(fields.field(Operand::Value), vol);
    if (S.context) S.gg = &gradGrid.emplace(fields.field(Operand::Gradient), vol);
    ShadeTable shade;
    if (S.shading) shade.build(t, s.shading.limit_jnd);
    S.shade = &shade;

    const double minSpacing = std::min({vol.spacing_mm[0], vol.spacing_mm[1], vol.spacing_mm[2]});
    S.h = s.step_voxels * minSpacing;
    S.eps = s.early_termination;
    S.tauStop = S.eps > 0 ? -std::log(S.eps) : std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d) S.inv[d] = 1.0 / vol.spacing_mm[d];

    // Macro cells: per cell "nothing to integrate" (DVR/sum) or the cell max (max).
    std::vector<std::uint8_t> emptyDist;
    if (s.empty_space_skipping) {
        S.mc = &fields.macroCells(t.operand);
        const MacroCells* mcg = S.context ? &fields.macroCells(Operand::Gradient) : nullptr;
        if (!isMax) {
            emptyDist.resize(S.mc->min.size());
            for (size_t c = 0; c < emptyDist.size(); ++c) {
                bool empty = !t.anyNonzero(S.mc->min[c], S.mc->max[c]);
                if (empty && S.context) empty = !t.contextAnyNonzero(mcg->min[c], mcg->max[c]);
                emptyDist[c] = empty ? 255 : 0;
            }
            chebyshevDistance(emptyDist, S.mc->cells);
        }
        S.emptyDist = &emptyDist;
        // 2% of the operand's range: neighbouring maxima differ by less than that over most of an
        // image, and a failed guess costs one more march of the ray.
        if (isMax && !S.mc->min.empty()) {
            const float lo = *std::min_element(S.mc->min.begin(), S.mc->min.end());
            const float top = *std::max_element(S.mc->max.begin(), S.mc->max.end());
            S.maxMargin = 0.02f * (top - lo);
            const auto& n = S.mc->cells;
            for (int d = 0; d < 3; ++d) S.coarseCells[d] = (n[d] + kCoarse - 1) / kCoarse;
            S.coarseMax.assign(size_t(S.coarseCells[0]) * S.coarseCells[1] * S.coarseCells[2], -std::numeric_limits<float>::infinity());
            for (int c = 0; c < n[2]; ++c)
                for (int b = 0; b < n[1]; ++b)
                    for (int a = 0; a < n[0]; ++a) {
                        float& m = S.coarseMax[(size_t(c / kCoarse) * S.coarseCells[1] + b / kCoarse) * S.coarseCells[0] + a / kCoarse];
                        m = std::max(m, S.mc->max[S.mc->index(a, b, c)]);
                    }
            S.cellCoarseMax.resize(S.mc->max.size());
            for (int c = 0; c < n[2]; ++c)
                for (int b = 0; b < n[1]; ++b)
                    for (int a = 0; a < n[0]; ++a)
                        S.cellCoarseMax[S.mc->index(a, b, c)] =
                            S.coarseMax[(size_t(c / kCoarse) * S.coarseCells[1] + b / kCoarse) * S.coarseCells[0] + a / kCoarse];
        }
    }

    // Steps of a quarter cell or more: finding each midpoint's cell is cheaper than walking the cells.
    // (Measured on the CT head at 512²: at 2 voxels 15–30 % faster, at 1.5 even, at 1 voxel slower.)
    S.stepMarch = S.mc && std::has_single_bit(unsigned(S.mc->block)) && s.step_voxels >= 0.25 * S.mc->block;

    const int W = camera.width, H = camera.height;
    RenderResult out = blankResult(W, H, t, S.h);
    std::vector<double> sumAcc(isSum ? size_t(W) * H : 0, 0.0);
    S.out = &out;
    S.sumAcc = &sumAcc;

    const bool rich = S.chroma || S.shading || S.context;
    const TileCaster cast = t.kind == OperatorKind::Dvr ? pickCaster<OperatorKind::Dvr>(preint, s.split_at_cells, rich)
                           : isSum                      ? pickCaster<OperatorKind::Sum>(preint, s.split_at_cells, rich)
                                                        : pickCaster<OperatorKind::Max>(false, s.split_at_cells, false);

    constexpr int tile = kTile;
    const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile, tiles = tilesX * tilesY;
    // The set-up above (fields, macro cells, skip tables) takes a good part of a second on a large
    // volume: a cancel asked meanwhile is heard here, not after the first tile.
    if (s.progress && !s.progress("render", 0, tiles, "tiles")) throw Cancelled();
    std::atomic<int> nextTile{0};
    int tilesDone = 0;  // under progressMutex
    std::atomic<bool> cancelled{false};
    std::atomic<std::uint64_t> samplesTotal{0}, skippedTotal{0};
    std::mutex progressMutex;
    // A tile of a dense volume at a fine step takes a good part of a second on a loaded machine: each
    // worker asks the progress callback (at most every 20 ms) between the rows of its tile too, so a
    // cancel is heard within a row rather than after the tile.
    const std::function<bool()> keepGoing = [&]() -> bool {
        if (cancelled.load(std::memory_order_relaxed)) return false;
        thread_local std::chrono::steady_clock::time_point lastAsked{};
        const auto now = std::chrono::steady_clock::now();
        if (now - lastAsked < std::chrono::milliseconds(20)) return true;
        lastAsked = now;
        std::lock_guard lock(progressMutex);
        if (!s.progress("render", tilesDone, tiles, "tiles")) cancelled = true;
        return !cancelled;
    };
    if (s.progress) S.keepGoing = &keepGoing;
    parallelFor(0, workerCount(), [&](std::ptrdiff_t w0, std::ptrdiff_t w1) {
        for (std::ptrdiff_t w = w0; w < w1; ++w) {
            Counters n;
            for (int i = nextTile++; i < tiles && !cancelled; i = nextTile++) {
                const int tx = (i % tilesX) * tile, ty = (i / tilesX) * tile;
                cast(S, tx, ty, std::min(W, tx + tile), std::min(H, ty + tile), n);
                if (s.progress) {  // from whichever thread finished the tile, one call at a time, counts in order
                    std::lock_guard lock(progressMutex);
                    if (!s.progress("render", ++tilesDone, tiles, "tiles")) cancelled = true;
                }
            }
            samplesTotal += n.samples;
            skippedTotal += n.skipped;
        }
    });
    if (cancelled) throw Cancelled();

    if (isSum) sumToLuminance(sumAcc, t, out);
    out.samples = samplesTotal;
    out.skipped_samples = skippedTotal;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.cpu_seconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    return out;
}

}  // namespace hdrvr
