#pragma once
// Where hdrvr's executables (the CLI and the viewer) find their resources at run time. Standard
// library only, so both `hdrvr` (CLI11) and `hdrvr-viewer` (Qt) link it.
#include <filesystem>
#include <vector>

namespace hdrvr::app {

// share/hdrvr beside the executable (an install) or the source tree's resources (a build).
std::filesystem::path resourceFolder();

// The folders searched for NAME.json display profiles, highest priority first:
// $HDRVR_DISPLAY_PATH (colon-separated), $XDG_CONFIG_HOME/hdrvr/displays (or ~/.config/…),
// /etc/hdrvr/displays, and resourceFolder()/displays.
std::vector<std::filesystem::path> displayFolders();

}  // namespace hdrvr::app
