#pragma once
// The cell march: the CPU ray caster's common cases (cpu_raycaster.h) in a function of their own, so
// that their state lives in registers. Header-only, instantiated with the tile caster.
#include "render/cpu/cell_skip.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hdrvr::cpu {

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
    const double h = S.h, invH = 1.0 / S.h;
    float maxX = -std::numeric_limits<float>::infinity(), bound = guess;
    bool hit = false;
    const std::int64_t nFull = nSeg - 1;  // steps 0 … nSeg − 2 are h long; the last one ends at t1
    const double tLastMid = 0.5 * (t0 + double(nSeg - 1) * h + t1);
    bool lastTaken = false;
    std::int64_t k = 0;  // the first full step not yet considered
    std::uint64_t taken = 0;
    // The cell walk, and the cells 1 … cIn per axis whose positions [cB − 0.5, (c+1)B − 0.5), widened
    // by the rounding, lie in [0, n − 1): their samples need no clamp.
    MacroWalk W(M, o, dv);
    int cIn[3];
    const int nDim[3] = {int(g.xmax) + 1, int(g.ymax) + 1, int(g.zmax) + 1};
    for (int d = 0; d < 3; ++d) cIn[d] = std::max(0, (nDim[d] - 1) / M.block - 1);
    // Sample positions of the full steps in 32.32 fixed point: step k is at X0 + k·dX (the error
    // grows by < 2⁻³³ voxel a step).
    const double tm0 = t0 + 0.5 * h;
    const std::int64_t X0 = toFixed(o[0] + tm0 * dv[0]), Y0 = toFixed(o[1] + tm0 * dv[1]), Z0 = toFixed(o[2] + tm0 * dv[2]);
    const std::int64_t dX = toFixed(h * dv[0]), dY = toFixed(h * dv[1]), dZ = toFixed(h * dv[2]);
    const FixedSampler fs(g);
    const int* c = W.c;
    const double* tMax = W.tMax;
    double tEnter = t0;
    W.enter(t0);
    for (;;) {
        const double txy = std::min(tMax[0], tMax[1]), tPlane = std::min(txy, tMax[2]);
        const int axis = tMax[2] < txy ? 2 : (tMax[1] < tMax[0] ? 1 : 0);
        if (skip.contributes(size_t(W.ci), bound)) {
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
        } else if (const Jump j = jumpOut(skip, W, bound, tPlane, t1, tEnter); j != Jump::Step) {
            if (j == Jump::Leave) break;
            continue;
        }
        if (!(tPlane < t1)) break;
        tEnter = tPlane;
        if (!W.advance(axis, tPlane)) break;
    }
    maxOut = maxX;
    hitOut = hit;
    accOut = acc;
    skipped += std::uint64_t(nSeg) - std::min<std::uint64_t>(taken, std::uint64_t(nSeg));
    return taken;
}

}  // namespace hdrvr::cpu
