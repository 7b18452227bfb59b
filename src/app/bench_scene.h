#pragma once
// What the render benchmarks (bench render, bench accuracy) render with, in one place: the transfer
// function of each operator and the converged reference every error figure is measured against.
#include "hdr/display/display_profile.h"
#include "render/auto_tf.h"
#include "render/derived_fields.h"
#include "render/operators.h"
#include "render/transfer_function.h"
#include "render/volume_renderer.h"

namespace hdrvr::cli {

// The Stanford CT head's DVR TF: its values are ≈ HU + 1024 (raw levels, not HU), so air and soft
// tissue stay faint and bone is bright (levels in JND of `profile`).
inline TransferFunction stanfordHeadDvrTf(const DisplayProfile& profile) {
    const double steps = profile.jndSteps();
    TransferFunction dvr;
    dvr.level.points = {{900, 0}, {1000, 0.15 * steps}, {1150, 0.2 * steps}, {1300, 0.2 * steps}, {1600, 0.95 * steps}};
    return dvr;
}

// The TF a benchmark renders operator `op` with: `dvr` for DVR, and for the sum and max operators the
// paper's baseline, the JND-linear ramp over the operator's operand (its whole range).
inline TransferFunction benchTransferFunction(Operator op, const DerivedFields& fields, const DisplayProfile& profile,
                                              const TransferFunction& dvr) {
    return kindOf(op) == OperatorKind::Dvr ? dvr : linearRamp(fields, operandOf(op), profile);
}

// The converged reference: step 1/8 voxel, pre-integrated, split at cell planes, no early termination
// (within 0.05 JND p99 of step 1/32 in bench accuracy).
inline RenderSettings convergedReferenceSettings() {
    RenderSettings s;
    s.step_voxels = 1.0 / 8;
    s.preintegrate = true;
    s.split_at_cells = true;
    s.early_termination = 0;
    return s;
}

}  // namespace hdrvr::cli
