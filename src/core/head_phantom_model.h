#pragma once
// The built-in CT head phantom as a model: an analytic head (skin, fat, skull with diploë, grey and
// white matter, lateral ventricles, frontal and maxillary sinuses with air, dense teeth) in LPS mm,
// centred at the origin, and what a CT voxel of it holds (partial volume, as a scanner's voxels do).
// The one generator of its voxels: the DICOM writer (dicom/head_phantom.h) stores them, and
// headPhantomVolume (render/head_phantom_volume.h) puts them in a Volume without DICOM for the viewer's
// and the renderers' tests. The standard library only.
#include <array>

namespace hdrvr {

// HU of the phantom at LPS point (x, y, z) in mm, head centred at the origin; rounded to whole HU
// and limited to the 12-bit stored range (−1024 … 3071), i.e. exactly what the DICOM files hold.
float headPhantomHu(double x_mm, double y_mm, double z_mm);

// What a CT voxel of size `size_mm` centred at (x, y, z) holds: the partial-volume mean of
// headPhantomHu over a 4×4×4 grid of points in the voxel's box, rounded to whole HU. A voxel whose
// centre and outermost sub-samples agree is taken as uniform (most are), so only boundary voxels pay
// for the grid. Without it, hard-edged voxels seen end-on show the slices as terraces (rings) in
// every rendering of the default volume.
float headPhantomVoxelHu(double x_mm, double y_mm, double z_mm, const std::array<double, 3>& size_mm);

}  // namespace hdrvr
