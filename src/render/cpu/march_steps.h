#pragma once
// The step march: the cell march's cases (march_cells.h) for coarse steps, finding each midpoint's
// cell from its fixed-point position. Header-only, instantiated with the tile caster.
#include "render/cpu/cell_skip.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hdrvr::cpu {

// The same operators as marchFast, stepping by samples rather than cells: with steps of a quarter cell
// or more (the coarse settings, where a cell holds a few samples) the cell of each midpoint is cheaper
// to find from its fixed-point position (shifts) than by walking the cells. A midpoint in a cell that
// cannot contribute is not sampled (the cell's min/max bound its samples). Jumps: DVR/sum, from a
// cell at Chebyshev distance r + 1 ≥ 2 of the nearest one with something to integrate, out of the
// empty cube of 2r + 1 cells around it; max, out of a coarse block below the bound. Needs macro
// cells of 2^s voxels. Returns and leaves what marchFast does. `step`: the step (mm of ray
// parameter) where it is not the scene's.
template <OperatorKind Kind>
std::uint64_t marchSteps(const Scene& S, const Grid& g, const Vec3& o, const Vec3& dv, double t0, double t1,
                         std::int64_t nSeg, float guess, double& accOut, float& maxOut, bool& hitOut, std::uint64_t& skipped,
                         double step = 0) {
    constexpr bool isMax = Kind == OperatorKind::Max, isDvr = Kind == OperatorKind::Dvr;
    const MacroCells& M = *S.mc;
    const Table1D& q = S.t->quantity;
    const double h = step > 0 ? step : S.h;
    const double B = M.block, invH = 1.0 / h, tauStop = S.tauStop, inf = std::numeric_limits<double>::infinity();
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

}  // namespace hdrvr::cpu
