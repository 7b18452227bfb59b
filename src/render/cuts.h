#pragma once
// Cuts into a volume: a crop box, clip half-spaces and a thick slab, all in patient coordinates (LPS,
// mm). Every one is an intersection of half-spaces n·x ≥ d, a convex set, so a ray keeps one closed
// segment of its parameter interval and a renderer narrows [t0, t1] to it analytically: rays are cut
// exactly at the planes (not at voxel boundaries), sum operators integrate the kept length only, max
// operators take the maximum over the kept segment (the values at its ends included), and the fields
// (gradients, shading normals) stay those of the data.
#include "render/camera.h"

#include <optional>
#include <vector>

namespace hdrvr {

// Keep normal·x ≥ offset (x in LPS mm; the normal need not be unit, only non-zero).
struct HalfSpace {
    Vec3 normal{0, 0, 1};
    double offset = 0;  // mm times |normal|
    bool operator==(const HalfSpace&) const = default;
};

// Keep lo ≤ x ≤ hi per LPS axis, mm.
struct CropBox {
    Vec3 lo{}, hi{};
    bool operator==(const CropBox&) const = default;
};

// Keep the points within thickness_mm / 2 of the plane through centre perpendicular to the normal (a
// thick slab). No normal: the camera's viewing direction (the slab follows the camera).
struct Slab {
    Vec3 centre{};
    double thickness_mm = 1;
    std::optional<Vec3> normal;
    bool operator==(const Slab&) const = default;
};

constexpr int kMaxClipPlanes = 6;
// The most half-spaces cutHalfSpaces gives: the crop box's six faces, the clip planes, the slab's two.
constexpr int kMaxCutHalfSpaces = 6 + kMaxClipPlanes + 2;

struct Cuts {
    std::optional<CropBox> crop;
    std::vector<HalfSpace> clips;  // at most kMaxClipPlanes
    std::optional<Slab> slab;
    bool empty() const { return !crop && clips.empty() && !slab; }
    bool operator==(const Cuts&) const = default;
};

// The LPS axis-aligned box around a volume's voxel box (the crop box that keeps all of it).
CropBox volumeBounds(const Volume& v);

// InputError for cuts no renderer takes: a non-finite number, an empty crop box (lo > hi on an axis),
// a zero normal, more than kMaxClipPlanes clip planes, a slab thickness ≤ 0.
void checkCuts(const Cuts& c);

// The cuts as half-spaces (crop box faces, clip planes, the slab's two planes; the slab perpendicular
// to `viewDir`, a unit vector, when it has no normal of its own), normals of unit length.
std::vector<HalfSpace> cutHalfSpaces(const Cuts& c, const Vec3& viewDir);

// Narrows [t0, t1] of the ray origin + t·dir (LPS mm) to the part inside every half-space; false when
// nothing is left. cutStart / cutEnd: whether t0 / t1 now lie on a cut plane (moved inwards).
bool clipRayInterval(const std::vector<HalfSpace>& halfSpaces, const Vec3& origin, const Vec3& dir, double& t0,
                     double& t1, bool& cutStart, bool& cutEnd);

}  // namespace hdrvr
