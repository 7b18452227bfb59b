#pragma once
// The built-in CT head phantom: an analytic head (skin, fat, skull with diploë, grey and white matter,
// lateral ventricles, frontal and maxillary sinuses with air, dense teeth) integrated over the voxels of
// an anisotropic grid (partial volume, as a scanner's voxels are) and written as a real DICOM CT series through DCMTK (12-bit unsigned, intercept −1024 HU).
// It is hdrvr's default input: `hdrvr render` with no input reads it back through the importer.
#include "hdr/progress.h"
#include "render/volume.h"

#include <array>
#include <filesystem>

namespace hdrvr::dicom {

struct HeadPhantomSpec {
    int columns = 160, rows = 160, slices = 64;
    double pixel_mm = 1.25;  // in-plane; 160 × 1.25 mm = 200 mm field of view holds an adult head
    double slice_mm = 2.5;   // slice spacing (anisotropic on purpose)
};

// HU of the phantom at LPS point (x, y, z) in mm, head centred at the origin; rounded to whole HU
// and limited to the 12-bit stored range (−1024 … 3071), i.e. exactly what the DICOM files hold.
float headPhantomHu(double x_mm, double y_mm, double z_mm);

// What a CT voxel of size `size_mm` centred at (x, y, z) holds: the partial-volume mean of
// headPhantomHu over a 4×4×4 grid of points in the voxel's box, rounded to whole HU. A voxel whose
// centre and outermost sub-samples agree is taken as uniform (most are), so only boundary voxels pay
// for the grid. Without it, hard-edged voxels seen end-on show the slices as terraces (rings) in
// every rendering of the default volume.
float headPhantomVoxelHu(double x_mm, double y_mm, double z_mm, const std::array<double, 3>& size_mm);

// Writes `spec.slices` files CT0001.dcm … into `dir` (created if needed). Throws hdrvr::Error when a
// file cannot be written, hdrvr::Cancelled when progress ("write", slices) returns false. UIDs are
// fixed (2.25 UUID-derived), so two writes give identical files.
void writeHeadPhantom(const std::filesystem::path& dir, const HeadPhantomSpec& spec = {}, const ProgressCallback& progress = {});

// Writes the phantom into a private temporary folder, reads it back through SeriesScanner and
// VolumeLoader, removes the folder and returns the volume. `progress` sees each of those stages.
Volume loadDefaultPhantom(const HeadPhantomSpec& spec = {}, const ProgressCallback& progress = {});

}  // namespace hdrvr::dicom
