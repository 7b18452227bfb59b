#pragma once
// A synthetic CT head built in code (HU): skin, fat, skull with diploë, brain with grey/white contrast,
// ventricles, a sinus with air and dense teeth, in air. The viewer's default volume in a build without
// the DICOM importer, and a small input for the GUI tests.
#include "core/volume.h"

namespace hdrvr::viewer {

// n × n × (3n/4) voxels over a 220 mm field of view (anisotropic: slices 4/3 thicker).
Volume syntheticHead(int n = 96);

}  // namespace hdrvr::viewer
