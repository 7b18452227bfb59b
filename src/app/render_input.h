#pragma once
// The options of the commands that read a volume (render, slices, measure): INPUT, --series and
// --raw, resolved by sources::resolveVolume (app/sources/volume_source.h), and patient points.
#include "render/camera.h"

#include <string>

namespace CLI {
class App;
}

namespace hdrvr::cli {

// INPUT, --series and --raw as sources::resolveVolume takes them, for the commands that read a volume.
void addVolumeInputOptions(CLI::App* sub, std::string& input, std::string& raw, std::string& series);

// A patient point "X,Y,Z" (three finite numbers, mm, LPS) given to `option` (named in the error).
Vec3 parsePatientPoint(const std::string& text, const std::string& option);

}  // namespace hdrvr::cli
