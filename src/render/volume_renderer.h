#pragma once
// The renderer interface (pbrt style: small header, backends beside it). A renderer turns derived
// fields + bound tables + a camera into an absolute-luminance image in cd/m² (plus chroma); it knows
// nothing about displays beyond the tables' black and peak. CpuRaycaster is the reference; the GPU
// path (src/render/vtk) is tested against it.
#include "core/image.h"
#include "core/progress.h"
#include "render/camera.h"
#include "render/cuts.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hdrvr {

// Phong shading whose effect on luminance is limited to `limit_jnd` JNDs (paper §6, future work): a
// sample of TF level ℓ and Phong factor s ∈ [0, 1] emits as if its level were ℓ − limit_jnd·(1 − s), so a
// fully shadowed homogeneous slab shows exactly limit_jnd JNDs below its target. Headlight, two-sided.
struct Shading {
    bool enabled = false;
    double limit_jnd = 30;
    double ambient = 0.3, diffuse = 0.7, specular = 0.2, shininess = 24;
};

struct RenderSettings {
    // Step along the ray, in units of the smallest voxel spacing. 0.25 is the default quality: the
    // fastest setting that stays under 0.5 JND p99 on every scene of `hdrvr bench accuracy`.
    double step_voxels = 0.25;
    bool preintegrate = true;     // pre-integrated TFs (Engel et al. 2001) for DVR and sum
    double early_termination = 1e-4;  // DVR: stop when the transmittance falls below this (0 = never)
    bool empty_space_skipping = true;
    // Cut steps where the ray crosses a plane through voxel centres (where trilinear interpolation has
    // its kinks): more samples, but O(h²) instead of O(h) convergence on sharp data (see bench accuracy).
    bool split_at_cells = true;
    // Take every voxel cell a ray crosses whole, from the cubic trilinear interpolation is along the
    // ray inside it: max its exact maximum, DVR and sum pre-integrated over as many sub-pieces as the
    // cubic's distance from its chord needs (render/cpu/march_cubic.h). CPU renderer, operand-only
    // scenes (no shading, chroma, context or padding); elsewhere the step settings above apply.
    bool cubic_cells = false;
    // Max with cubic_cells: 0 takes the cubic's exact maximum. A step (voxels) takes the maximum over
    // the samples the split step march takes at that step (each step's pieces between the planes
    // through voxel centres at their midpoints, and the planes themselves): that march's image, from
    // the cubic march's cells (a cell whose cubic cannot beat the ray's maximum so far holds no sample
    // that can). The two differ where a ray's maximum lies on the voxel box's faces, which samples
    // at step midpoints never reach.
    double cubic_max_step_voxels = 0;
    Shading shading;
    // Crop box, clip planes, thick slab (render/cuts.h); none by default.
    Cuts cuts;
    // Fraction of rows done, called from the render's threads one call at a time (a GUI marshals it to
    // its own thread); returning false cancels: render() then throws Cancelled.
    ProgressCallback progress;
};

struct RenderResult {
    Image luminance;          // cd/m² at the eye, L_black where nothing is seen
    Image a_star, b_star;     // CIE a*, b* per pixel when the TF has chroma; empty otherwise
    Image projected;          // max operators: the projected maximum of the operand (0 where no hit)
    std::vector<std::uint8_t> hit;  // max operators: 1 where the ray met a non-padding sample
    double seconds = 0;      // wall clock
    double cpu_seconds = 0;  // process CPU time over the render (all threads; robust on a loaded machine)
    double step_mm = 0;
    std::uint64_t samples = 0;          // samples evaluated
    std::uint64_t skipped_samples = 0;  // samples skipped by empty-space skipping / max bounds
    size_t clipped_pixels = 0;          // sum: pixels above the display's peak (clamped)
};

// The viewer's full-quality frame for an operator of `kind`: the fastest setting `hdrvr bench render`
// measured perceptually lossless (p99 ≤ 1 JND and max ≤ 5 against the converged render) on the CT
// head, the built-in phantom and a 512×512×400 series — the cubic march (for max over the converged
// render's samples, 1/8 voxel: its exact maximum is off that render at the voxel box's faces);
// where it does not apply (the GPU path, shading, chroma, context, padding) steps of half a voxel,
// pre-integrated, split at cells.
RenderSettings fullQualitySettings(OperatorKind kind);

// The finest step a render takes, in voxels: bench accuracy's 1/32 voxel, the render that checks the
// 1/8-voxel converged reference every other error figure is measured against (a quarter of its step).
constexpr double kMinStepVoxels = 1.0 / 32;
// The most samples one render may estimate to take (pixels × steps along the volume's diagonal):
// ~1e11 is hours on a workstation, beyond anything a reader waits for.
constexpr double kMaxRenderSamples = 1e11;

// InputError for settings no renderer takes: a step outside [1/16, 64] voxels, an early termination
// outside [0, 1), a negative or non-finite shading limit, cuts checkCuts refuses. Every renderer calls it first.
void checkRenderSettings(const RenderSettings& s);
// The same, and InputError when the render of `volume` by `camera` would take more than
// kMaxRenderSamples samples (the estimate is in the message).
void checkRenderSettings(const RenderSettings& s, const Camera& camera, const Volume& volume);

class VolumeRenderer {
public:
    virtual ~VolumeRenderer() = default;
    virtual std::string name() const = 0;
    // Throws InputError for bad settings (step ≤ 0, …) and Cancelled when progress returns false.
    virtual RenderResult render(const DerivedFields& fields, const RenderTables& tables, const Camera& camera,
                                const RenderSettings& settings) = 0;
};

// Applies a (re-bound) TF to a max render's projected maxima without rendering again.
Image applyMaxTf(const RenderResult& r, const RenderTables& tables);

// A W × H result before any ray is cast, as every renderer starts it: luminance at the tables' black,
// a*/b* at 0 when the TF has chroma, projected maxima and hit mask for max operators; step_mm set.
RenderResult blankResult(int width, int height, const RenderTables& tables, double step_mm);

// Sum operators: per-pixel line integrals of luminance-above-black (one per pixel of r.luminance) to
// cd/m² by the tables' normalisation (reference length or image maximum), clamped at peak and counted
// in r.clipped_pixels. Shared by every renderer so they normalise identically.
void sumToLuminance(const std::vector<double>& sums, const RenderTables& tables, RenderResult& r);

}  // namespace hdrvr
