#include "render/cpu/skip_tables.h"

#include <algorithm>
#include <limits>

namespace hdrvr::cpu {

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

void bindSkipTables(Scene& S, const DerivedFields& fields, const RenderTables& t, std::vector<std::uint8_t>& emptyDist) {
    S.mc = &fields.macroCells(t.operand);
    const MacroCells* mcg = S.context ? &fields.macroCells(Operand::Gradient) : nullptr;
    if (t.kind != OperatorKind::Max) {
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
    if (t.kind == OperatorKind::Max && !S.mc->min.empty()) {
        const float lo = *std::min_element(S.mc->min.begin(), S.mc->min.end());
        const float top = *std::max_element(S.mc->max.begin(), S.mc->max.end());
        S.maxMargin = 0.02f * (top - lo);
        const auto& n = S.mc->cells;
        std::array<int, 3> coarseCells{};
        std::vector<float> coarseMax;  // the maximum over kCoarse³ macro cells
        for (int d = 0; d < 3; ++d) coarseCells[d] = (n[d] + kCoarse - 1) / kCoarse;
        coarseMax.assign(size_t(coarseCells[0]) * coarseCells[1] * coarseCells[2], -std::numeric_limits<float>::infinity());
        for (int c = 0; c < n[2]; ++c)
            for (int b = 0; b < n[1]; ++b)
                for (int a = 0; a < n[0]; ++a) {
                    float& m = coarseMax[(size_t(c / kCoarse) * coarseCells[1] + b / kCoarse) * coarseCells[0] + a / kCoarse];
                    m = std::max(m, S.mc->max[S.mc->index(a, b, c)]);
                }
        S.cellCoarseMax.resize(S.mc->max.size());
        for (int c = 0; c < n[2]; ++c)
            for (int b = 0; b < n[1]; ++b)
                for (int a = 0; a < n[0]; ++a)
                    S.cellCoarseMax[S.mc->index(a, b, c)] =
                        coarseMax[(size_t(c / kCoarse) * coarseCells[1] + b / kCoarse) * coarseCells[0] + a / kCoarse];
    }
}

}  // namespace hdrvr::cpu
