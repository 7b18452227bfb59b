#pragma once
// The built-in head phantom's voxels (hdr/head_phantom_model.h) in a Volume, straight from the model:
// for the viewer and the renderers where a test wants the phantom without writing and reading DICOM.
#include "core/volume.h"

#include <array>

namespace hdrvr {

// An axial stack of `dims` voxels of `spacing_mm` (mm), centred on the head, LPS axes, HU as the
// DICOM series of the same grid holds them (headPhantomVoxelHu); modality CT. Throws InputError when
// a dimension or spacing is not positive.
Volume headPhantomVolume(const std::array<int, 3>& dims, const std::array<double, 3>& spacing_mm);

}  // namespace hdrvr
