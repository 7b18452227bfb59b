#pragma once
// Transfer-function presets as JSON (resources/presets/*.json) and tf.json, the TF a render used.
// Part of hdrvr_render_io (nlohmann-json). A preset names its operator and gives its TF either in JND
// ("unit": "jnd") or as a fraction of the display's JND budget ("unit": "fraction", 0 … 1), so a preset
// made for one display transfers to another by its JND fraction:
//   {"name": "...", "description": "...", "operator": "dvr", "unit": "fraction",
//    "level": [[x, y], …], "a_star": [[x, a], …], "b_star": [[x, b], …],          (chroma optional)
//    "reference_mm": 10,                                                          (optional)
//    "focus_context": {"budget_fraction": 0.416},                                 (optional)
//    "shading": {"limit_fraction": 0.1},                                          (optional)
//    "slab": {"thickness_mm": 20}}                                                (optional)
// "shading" turns Phong shading on with its effect limited to that fraction of the display's JND
// budget (volume_renderer.h Shading::limit_jnd), so a surface preset keeps its relief on every display.
// "slab" asks for a thick slab of that thickness (render/cuts.h Slab) perpendicular to the viewing
// direction: thick-slab MIP. Where it is centred is the reader's (the viewer's crosshair, the
// volume's centre for `hdrvr render` unless --slab says otherwise).
#include "hdr/display/display_profile.h"
#include "render/auto_tf.h"
#include "render/transfer_function.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

struct Preset {
    std::string name, description;
    Operator op = Operator::Dvr;
    bool fraction = true;             // levels as a fraction of jnd_steps (else JND)
    TransferFunction tf;              // levels in the preset's unit
    double reference_mm = 0;          // 0 = default
    std::optional<double> context_budget_fraction;  // focus+context requested
    std::optional<double> shading_limit_fraction;   // Phong shading requested, limit as a fraction of jnd_steps
    std::optional<double> slab_mm;                  // a thick slab requested, its thickness
    // The TF for a display: levels scaled by its jnd_steps when `fraction`.
    TransferFunction forDisplay(const DisplayProfile& profile) const;
    // The shading limit in JND on a display, 0 when the preset asks for no shading.
    double shadingLimitJnd(const DisplayProfile& profile) const;
};

// Throws InputError naming `origin` and the field; unknown fields are refused, listing the valid ones.
Preset parsePreset(const std::string& jsonText, const std::string& origin);
Preset loadPreset(const std::filesystem::path& file);

// tf.json: the bound TF in JND and as fractions, with the display's figures and the operator.
// The presets a user can name: every *.json in `folders`, highest priority first (the user's own,
// then the built-in ones), by the preset's "name"; a name found twice is the first folder's (a user
// preset of the same name shadows the built-in one). A file that does not parse is left out and
// its error added to `problems` (when given), so one broken file hides no other preset.
struct PresetFolder {
    std::filesystem::path path;
    std::string source;  // "user", "built-in"
};
struct PresetEntry {
    Preset preset;
    std::filesystem::path file;
    std::string source;
};
std::vector<PresetEntry> listPresets(const std::vector<PresetFolder>& folders, std::vector<std::string>* problems = nullptr);
// The preset named `name` among `presets`; nullptr when there is none.
const PresetEntry* findPreset(const std::vector<PresetEntry>& presets, const std::string& name);

std::string transferFunctionToJson(const TransferFunction& tf, Operator op, const DisplayProfile& profile,
                                   const RenderTables& tables);

}  // namespace hdrvr
