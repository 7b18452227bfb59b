#pragma once
// Empty-space skipping for the CPU ray caster's marches: which macro cells a march may skip, which
// box of cells it may leave in one jump, and where the ray leaves that box. One definition for the
// cell march (march_cells.h), the step march (march_steps.h) and the exact march (march_exact.h).
#include "render/cpu/scene.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace hdrvr::cpu {

// What a march may skip, per macro cell: whether the cell can contribute (max: its maximum beats the
// bound; DVR/sum: the TF is not zero anywhere in it), and a box of cells [lo, lo + size) around it
// that the ray can leave in one jump (size 0: none). DVR/sum: at Chebyshev distance r + 1 ≥ 2 of the
// nearest cell with something to integrate, the centre of an empty cube of 2r + 1 cells. Max: the
// coarse block, when all of it is below the bound.
template <OperatorKind Kind>
struct CellSkip {
    const Scene& S;
    HDRVR_HOT_INLINE bool contributes(size_t ci, float bound) const {
        if constexpr (Kind == OperatorKind::Max) return S.mc->max[ci] > bound;
        else return (*S.emptyDist)[ci] == 0;
    }
    HDRVR_HOT_INLINE int box(size_t ci, const int c[3], int lo[3], float bound) const {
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

// A ray's walk through the macro cells (a 3D DDA, Amanatides & Woo 1987), shared by the cell and
// cubic marches: the cell it is in (c, ci), where it leaves it along each axis (tMax), and one cell
// further along the axis whose plane comes first.
struct MacroWalk {
    const MacroCells& M;
    const Vec3& o;
    const Vec3& dv;
    double B, invB;
    double invDv[3], tDelta[3], tMax[3];
    int dir[3], c[3];
    std::ptrdiff_t stride[3], ci = 0;

    HDRVR_HOT_INLINE MacroWalk(const MacroCells& cells, const Vec3& origin, const Vec3& direction)
        : M(cells), o(origin), dv(direction), B(cells.block), invB(1.0 / cells.block) {
        const double inf = std::numeric_limits<double>::infinity();
        const std::ptrdiff_t axisStride[3] = {1, M.cells[0], std::ptrdiff_t(M.cells[0]) * M.cells[1]};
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
        }
    }
    // The cell holding the ray at tt, and where the ray leaves it along each axis.
    HDRVR_HOT_INLINE void enter(double tt) {
        const double inf = std::numeric_limits<double>::infinity();
        for (int d = 0; d < 3; ++d) {
            const double pe = o[d] + tt * dv[d];
            c[d] = std::clamp(static_cast<int>((pe + 0.5) * invB), 0, M.cells[d] - 1);
            tMax[d] = dir[d] == 0 ? inf : tt + ((dir[d] > 0 ? c[d] + 1 : c[d]) * B - 0.5 - pe) * invDv[d];
        }
        ci = std::ptrdiff_t(M.index(c[0], c[1], c[2]));
    }
    // Into the next cell along `axis`, whose plane the ray crosses at tPlane; false once it leaves
    // the grid.
    // (Every axis by a constant index and a select, none by `axis`: the walk's state then stays in
    // registers instead of going through memory, whose store-to-load latency sat on its critical path.)
    HDRVR_HOT_INLINE bool advance(int axis, double tPlane) {
        bool inside = true;
        std::ptrdiff_t step = 0;
        for (int d = 0; d < 3; ++d) {
            const bool on = d == axis;
            c[d] += on ? dir[d] : 0;
            inside = inside && (!on || unsigned(c[d]) < unsigned(M.cells[d]));
            step = on ? stride[d] : step;
            tMax[d] = on ? tPlane + tDelta[d] : tMax[d];
        }
        ci += step;
        return inside;
    }
};

// The ray parameter where a ray o + t·dv (voxel coordinates; invDv = 1/dv, dir its signs, 0 where dv
// is 0) leaves the box of macro cells [lo, lo + size) (cells of B voxels; cell c holds
// [cB − 0.5, (c+1)B − 0.5)), plus 1e-6 voxel: the cell found there is outside the box whatever the
// rounding (else the ray could jump to the same face forever).
HDRVR_HOT_INLINE double boxExit(const int lo[3], int size, double B, const Vec3& o, const double invDv[3], const int dir[3]) {
    double tJump = std::numeric_limits<double>::infinity();
    int dJ = 0;
    for (int d = 0; d < 3; ++d) {
        if (dir[d] == 0) continue;
        const double tb = ((dir[d] > 0 ? lo[d] + size : lo[d]) * B - 0.5 - o[d]) * invDv[d];
        if (tb < tJump) {
            tJump = tb;
            dJ = d;
        }
    }
    return tJump + 1e-6 * std::abs(invDv[dJ]);
}

// Where the walk goes from a cell that cannot contribute: out of the box of empty cells around it in
// one jump (Jumped: the walk is in the cell there, tEnter at the jump), past the segment's end t1
// (Leave), or on to the next cell as usual (Step: no box, or it ends within this cell).
enum class Jump { Step, Jumped, Leave };
template <OperatorKind Kind>
HDRVR_HOT_INLINE Jump jumpOut(const CellSkip<Kind>& skip, MacroWalk& W, float bound, double tPlane, double t1, double& tEnter) {
    int lo[3];
    const int size = skip.box(size_t(W.ci), W.c, lo, bound);
    if (size == 0) return Jump::Step;
    const double tJump = boxExit(lo, size, W.B, W.o, W.invDv, W.dir);
    if (!(tJump < t1)) return Jump::Leave;
    if (!(tJump > tPlane)) return Jump::Step;
    tEnter = tJump;
    W.enter(tJump);
    return Jump::Jumped;
}

}  // namespace hdrvr::cpu
