#include "app/cli.h"
#include "app/progress_line.h"
#include "hdr/error.h"
#include "hdr/present.h"

#include <charconv>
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
    // The whole text must be WIDTHxHEIGHT; from_chars reports an out-of-range number instead of
    // wrapping it (sscanf's %d turned 4294967297 into 1).
    const auto bad = [&] { return InputError("--size '" + s + "' is not WIDTHxHEIGHT with both in 1..16384"); };
    const size_t x = s.find_first_of("xX");
    if (x == std::string::npos) throw bad();
    int w = 0, h = 0;
    const char* b = s.data();
    const auto rw = std::from_chars(b, b + x, w);
    const auto rh = std::from_chars(b + x + 1, b + s.size(), h);
    if (rw.ec != std::errc{} || rw.ptr != b + x || rh.ec != std::errc{} || rh.ptr != b + s.size() || w < 1 || h < 1 ||
        w > 16384 || h > 16384)
        throw bad();
    return {w, h};
}

void addFactorizationOption(CLI::App* sub, std::string& value) {
    sub->add_option("--factorization", value,
                    "dual-modulation: jnd-optimal (backlight chosen to minimise the JND error of the shown image) or "
                    "seetzen (local maxima, panel = target / backlight; Seetzen et al. 2004)")
        ->check(CLI::IsMember({toString(FactorizationMethod::JndOptimal), toString(FactorizationMethod::Seetzen)}))
        ->capture_default_str();
}

void printDisplayWarnings(const DisplayFrame& frame) {
    if (frame.warnings.empty()) return;
    app::clearCliProgress();
    for (const auto& w : frame.warnings) std::cerr << "hdrvr: warning: " << w << "\n";
}

}  // namespace hdrvr::cli
