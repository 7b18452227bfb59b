#pragma once
// What the CPU ray caster's marches share: the scene bound once per render (fields, tables, skip
// tables, settings, outputs) and the per-worker counters.
#include "render/cpu/cubic_batch.h"
#include "render/cpu/sampling.h"
#include "render/camera.h"
#include "render/shade_table.h"
#include "render/volume_renderer.h"

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace hdrvr::cpu {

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
    std::vector<float> cellCoarseMax;  // max: per macro cell, the maximum of its coarse block of kCoarse³ cells
    bool pad = false, chroma = false, shading = false, context = false;
    bool stepMarch = false;  // DVR/sum, plain: step by samples (marchSteps) rather than cells
    bool cubic = false;      // whole voxel cells from their cubics (marchCubic)
    double cubicMaxStep = 0;  // max, cubic: the split step march's step (mm) whose samples are taken; 0: the exact maximum
    double cubicDeviation = 0;  // DVR/sum, cubic: a sub-piece's largest distance from its chord (operand units)
    const CellMaxBytes* cellMax = nullptr;  // max, cubic: per voxel cell
    // DVR/sum, cubic: per macro cell the integrand where it is constant over all the cell's values,
    // else −1 (null: none is).
    const float* macroFlat = nullptr;
    const Scene* prepass = nullptr;         // max, cubic: the scene of the quick march before it
    // DVR/sum, cubic: the SIMD kernels that walk the cells and integrate them in batches (null: the
    // scalar march), and what they read.
    CubicWalkKernel cubicWalk{nullptr, nullptr};
    CubicBatchTables cubicTables{};
    float nonzeroLo = 0, nonzeroHi = 0;  // DVR/sum: the operand values between the TF's first and last non-zero node
    Shading sh;
    std::vector<HalfSpace> cuts;  // RenderSettings::cuts as half-spaces (none: the whole voxel box)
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
constexpr double kCubicPrepassVoxels = 8;  // max, cubic: the quick march's step
// Max, cubic over the split march's samples: the quick march's planes apart along the ray's major
// axis (bench render, lossless max: 4, 8, 16 planes 52, 50, 50 ms on the phantom; CT head 82 at 4,
// 79 at 8).
constexpr double kCubicSamplesPrepassPlanes = 8;

}  // namespace hdrvr::cpu
