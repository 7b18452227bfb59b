#pragma once
// Where hdrvr's executables (the CLI and the viewer) find their resources at run time. Standard
// library only, so both `hdrvr` (CLI11) and `hdrvr-viewer` (Qt) link it.
#include "render/io/preset_json.h"

#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr::app {

// share/hdrvr beside the executable (an install) or the source tree's resources (a build).
std::filesystem::path resourceFolder();

// The folders searched for NAME.json display profiles, highest priority first:
// $HDRVR_DISPLAY_PATH (colon-separated), $XDG_CONFIG_HOME/hdrvr/displays (or ~/.config/…),
// /etc/hdrvr/displays, and resourceFolder()/displays.
std::vector<std::filesystem::path> displayFolders();

// The user's configuration folder for `kind` ("displays", "presets"): $XDG_CONFIG_HOME/hdrvr/KIND,
// or ~/.config/hdrvr/KIND; empty when neither variable is set.
std::filesystem::path userConfigFolder(const std::string& kind);

// The PACS configuration files, lowest priority first: the site's /etc/hdrvr/pacs.json, then the
// user's (userConfigFolder("")/pacs.json), as dicom/net/pacs_config.h's loadPacsConfig takes them.
std::vector<std::filesystem::path> pacsConfigFiles();

// The folders searched for TF presets (listPresets), highest priority first: the user's own
// (userConfigFolder("presets"), source "user"), then resourceFolder()/presets ("built-in").
std::vector<PresetFolder> presetFolders();

// The manual: the README, as installed (share/hdrvr/manual/README.md, its images beside it) or, in a
// build, the source tree's. The viewer's Help → Manual shows it; it may be absent (a stripped install).
std::filesystem::path manualFile();

// The preset the viewer opens a CT study (values in HU) with: a clinical first image, bone and skin
// as shaded surfaces (resources/presets).
inline constexpr const char* kClinicalCtPreset = "ct-skin-bone-shaded-dvr";

}  // namespace hdrvr::app
