#pragma once
// Scenes whose rendering integral has a closed form (STYLE.md §6, pbrt's integrator tests), for the
// accuracy benchmark and the tests. Each volume holds a clamped signed-distance field (mm, > 0 inside)
// and the TF is a step at distance 0 from level 0 to the scene's level; the clamp range is symmetric,
// so with an even table size the step falls exactly halfway between two table nodes and the tabulated
// extinction's edge sits at distance 0. The closed form:
//   DVR slab/sphere: L = L_black + L_A·(1 − exp(−σ·c)), c the chord through the object (mm)
//   sum constant cube: L = L_black + e·c/D_ref;  max constant cube: L = L(level)
// Orthographic camera; pixels whose ray misses the volume box are left out of `mask`, and so are the
// sphere's rim pixels whose chord is shorter than 8 voxels (there the voxelisation of the surface, not
// the integration, dominates: a chord c is off by ~h²·R/(2c·R) relative, which the JND metric at low
// luminance magnifies).
#include "hdr/display/display_profile.h"
#include "core/image.h"
#include "render/camera.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"

#include <memory>
#include <string>
#include <vector>

namespace hdrvr {

struct AnalyticScene {
    std::string name;
    std::shared_ptr<Volume> volume;
    Operator op = Operator::Dvr;
    TransferFunction tf;
    BindOptions bind;
    Camera camera;
    Image expected;                   // closed form, cd/m²
    std::vector<std::uint8_t> mask;   // pixels compared
    double extinction_per_mm = 0;     // DVR: σ inside
    double optical_depth = 0;         // DVR: σ · the largest chord
};

// A slab of thickness `thickness_mm` across the view (perpendicular to the view axis, +y), in a cube of
// `n` voxels of 1 mm; `optical_depth` = σ·thickness.
AnalyticScene slabScene(const DisplayProfile& profile, double optical_depth, int n = 48, int image = 48);
// A sphere of radius 0.4·n mm; `optical_depth` = σ·diameter.
AnalyticScene sphereScene(const DisplayProfile& profile, double optical_depth, int n = 48, int image = 48);
// A constant cube (all voxels `value`), TF constant `level`; op is a sum or max operator over the value.
// Viewed obliquely (azimuth 30°, elevation 25°) so the chords vary.
AnalyticScene constantCubeScene(const DisplayProfile& profile, Operator op, double level, int n = 16, int image = 48);

// The closed form for a scene after binding (it needs the bound σ or e).
void computeExpected(AnalyticScene& scene, const RenderTables& tables);

}  // namespace hdrvr
