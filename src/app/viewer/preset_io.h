#pragma once
// Saving a TF preset in the format render/preset_json.h reads (levels in JND of the display it was
// made on, "unit": "jnd"; or as fractions of its JND budget, "unit": "fraction").
#include "hdr/display/display_profile.h"
#include "render/io/preset_json.h"

#include <filesystem>
#include <string>

namespace hdrvr::viewer {

// JSON text of a preset; parsePreset(presetToJson(p)) gives p back.
std::string presetToJson(const Preset& preset);
// A preset from the TF as edited on `profile`, with levels stored as fractions of its jnd_steps so it
// transfers to other displays.
Preset makePreset(const std::string& name, Operator op, const TransferFunction& userTf, const DisplayProfile& profile,
                  std::optional<double> contextBudgetJnd, double referenceMm = 0);
// Throws Error naming the file when it cannot be written.
void savePreset(const Preset& preset, const std::filesystem::path& file);

}  // namespace hdrvr::viewer
