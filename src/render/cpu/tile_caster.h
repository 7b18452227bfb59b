#pragma once
// The CPU ray caster's work item: one tile of rays, cast by the march its operator kind and options
// select (march_cells.h, march_steps.h, march_exact.h). Every march is instantiated in one translation
// unit (tile_caster.cpp), so the hot kernels inline into the tile loop.
#include "render/cpu/scene.h"

namespace hdrvr::cpu {

// Casts the rays of pixels [x0, x1) × [y0, y1) (at most kTile × kTile) into S.out / S.sumAcc.
using TileCaster = void (*)(const Scene& S, int x0, int y0, int x1, int y1, Counters& n);

// The tile caster for `kind`; `preint`: pre-integrated sampling (ignored by max); `split`: steps cut
// at the voxel-centre planes; `rich`: chroma, shading or context (ignored by max).
TileCaster pickTileCaster(OperatorKind kind, bool preint, bool split, bool rich);

}  // namespace hdrvr::cpu
