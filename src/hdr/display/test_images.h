#pragma once
// Built-in synthetic luminance test images (cd/m²), so `hdrvr present` runs with no input.
#include "core/image.h"

#include <string>
#include <vector>

namespace hdrvr {

// "smooth": a log ramp over 0.06 … 2600 cd/m² left to right with a gentle vertical wave and two
//           broad Gaussian highlights — what dual modulation reproduces within 1 JND;
// "edges":  sharp bright/dark steps (a 2600 cd/m² bar on 0.06 cd/m², a checkerboard, fine text-like
//           lines) — where dual modulation physically fails (halos), for the report to show;
// "default": the top two thirds "smooth", the bottom third "edges".
// Throws InputError listing the names for an unknown one.
Image syntheticTestImage(const std::string& name, int width, int height);
std::vector<std::string> syntheticTestImageNames();

}  // namespace hdrvr
