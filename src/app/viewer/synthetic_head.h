#pragma once
// The built-in head phantom (hdr/head_phantom_model.h) on a small grid, straight from the model
// without DICOM: the quick input of the GUI tests.
#include "core/volume.h"

namespace hdrvr::viewer {

// n × n × (3n/4) voxels over the built-in phantom's 200 × 200 × 160 mm field (anisotropic).
Volume syntheticHead(int n = 96);

}  // namespace hdrvr::viewer
