#include "app/cli.h"
#include "app/resources.h"

#include <cstdlib>
#include <iostream>
#include <unistd.h>

namespace hdrvr::cli {
namespace fs = std::filesystem;

fs::path resourceFolder() { return app::resourceFolder(); }

std::vector<fs::path> displayFolders() { return app::displayFolders(); }

ProfileLibrary profileLibrary() { return ProfileLibrary(displayFolders()); }

void printJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

}  // namespace hdrvr::cli
