#include "app/cli.h"
#include "hdr/error.h"

#include <cstdio>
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

std::pair<int, int> parseImageSize(const std::string& s) {
    int w = 0, h = 0;
    char x = 0;
    if (std::sscanf(s.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w < 1 || h < 1 || w > 16384 || h > 16384)
        throw InputError("--size '" + s + "' is not WIDTHxHEIGHT with both in 1..16384");
    return {w, h};
}

}  // namespace hdrvr::cli
