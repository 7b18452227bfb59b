#pragma once
// The CPU ray caster's skip tables, built once per render from the operand's macro cells: DVR/sum,
// per cell the Chebyshev distance to the nearest cell with something to integrate; max, the margin
// below the neighbours' maxima and each cell's coarse-block maximum (cell_skip.h reads them).
#include "render/cpu/scene.h"

#include <array>
#include <cstdint>
#include <vector>

namespace hdrvr::cpu {

// In place: d[c] = 0 for the cells that are 0, else the Chebyshev distance (in cells, capped at 255)
// to the nearest of them (255 where there is none). Two chamfer passes over the 26-neighbourhood with
// unit weights are exact for the L∞ metric.
void chebyshevDistance(std::vector<std::uint8_t>& d, const std::array<int, 3>& n);

// Sets S.mc, S.emptyDist (into `emptyDist`, which must outlive the render), S.maxMargin and
// S.cellCoarseMax for tables `t` over `fields`; S.context must be set.
void bindSkipTables(Scene& S, const DerivedFields& fields, const RenderTables& t, std::vector<std::uint8_t>& emptyDist);

}  // namespace hdrvr::cpu
