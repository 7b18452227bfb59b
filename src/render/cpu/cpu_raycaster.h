#pragma once
// The CPU reference ray caster: front-to-back emission–absorption with the exact opacity of a step
// (α = 1 − exp(−σ·Δs), any Δs), sum and max of value / gradient / product, trilinear sampling,
// empty-space skipping over min/max macro cells (a DDA through the cells, distance-field jumps over
// empty runs, coarse blocks and a neighbour's maximum as a bound for max), early ray termination,
// 16×16 tiles through parallelFor. Every shortcut leaves the image of the plain march (tested).
//
// Sampling: a ray is cut at the volume's voxel box ([−0.5, n − 0.5] per axis, voxel coordinates) into
// steps of Δs mm, the last one shorter. Plain sampling evaluates each step at its midpoint;
// pre-integrated sampling takes the operand at both ends and integrates the tabulated TF exactly under
// the assumption that the operand varies linearly between them. With cubic_cells the operand-only
// scenes take no steps at all: every voxel cell a ray crosses is taken whole from the cubic the
// operand is along the ray there (march_cubic.h).
#include "render/renderer_registry.h"
#include "render/volume_renderer.h"

namespace hdrvr {

class CpuRaycaster final : public VolumeRenderer {
public:
    std::string name() const override { return kCpuRaycasterName; }
    RenderResult render(const DerivedFields& fields, const RenderTables& tables, const Camera& camera,
                        const RenderSettings& settings) override;
};

// Gives `registry` the CPU reference's factory (kCpuRaycasterName).
void provideCpuRenderers(RendererRegistry& registry);

}  // namespace hdrvr
