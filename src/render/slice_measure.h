#pragma once
// Measurements on the slice planes of render/mpr.h, in patient space (LPS, mm): the distance between
// two points, an elliptical region of interest on an axial, coronal or sagittal plane, and the value
// at a point. Everything is in patient millimetres, so anisotropic voxels, flipped or oblique series
// measure the same as a plain axial stack. The one measurement code of `hdrvr measure` and the
// viewer's slice views. Standard library only.
#include "render/mpr.h"
#include "core/volume.h"

#include <cstddef>

namespace hdrvr {

// Euclidean distance (mm) between two patient points. Throws InputError for a non-finite point.
double distanceMm(const Vec3& a, const Vec3& b);

// An ellipse on a plane: centred on patient point `centre` (the plane passes through it), with semi-axes
// along the plane's display axes (planeFrame: `semi_right_mm` along image x, `semi_down_mm` along y).
// A circle of radius r has both semi-axes r.
struct EllipseRoi {
    SlicePlane plane = SlicePlane::Axial;
    Vec3 centre{};
    double semi_right_mm = 0, semi_down_mm = 0;
};

struct RoiStats {
    SlicePlane plane = SlicePlane::Axial;
    double mean = 0, sd = 0, min = 0, max = 0;  // the volume's units (sliceValueUnit)
    double area_mm2 = 0;     // the ellipse's area inside the volume (π·a·b where it is all inside)
    size_t samples = 0;      // sample points inside the ellipse and the volume
    size_t outside = 0;      // sample points inside the ellipse but outside the volume (or padding)
    double pitch_mm = 0;     // the sampling grid's pitch
};

// Statistics of the volume over the ellipse. The ellipse is sampled on a square grid in its plane,
// centred on `centre`, at pitch min(finest voxel spacing / 2, smaller semi-axis / 8) (coarser where that
// would exceed 4·10⁶ samples), each sample interpolated as the slice views are (sampleVolume:
// trilinear, padding left out) — so the statistics are those of the continuous image the viewer
// shows, independent of how the plane cuts the voxel grid, and a small ROI still gets at least ~200
// samples. SD is the population SD over the samples. Samples outside the volume are left out (and
// area_mm2 shrinks with them). Throws InputError naming the value for a non-finite centre, a semi-axis
// not in (0, 10⁵] mm, or an ellipse with no sample inside the volume.
RoiStats ellipseRoiStats(const Volume& v, const EllipseRoi& roi);

}  // namespace hdrvr
