#pragma once
// Empty-space skipping for the CPU ray caster's marches: which macro cells a march may skip, which
// box of cells it may leave in one jump, and where the ray leaves that box. One definition for the
// cell march (march_cells.h), the step march (march_steps.h) and the exact march (march_exact.h).
#include "render/cpu/scene.h"

#include <cmath>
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

}  // namespace hdrvr::cpu
