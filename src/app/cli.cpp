#include "app/cli.h"
#include "app/progress_line.h"
#include "core/error.h"
#include "hdr/display/present.h"

#include <algorithm>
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

std::string jsonText(const nlohmann::json& j) { return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace); }
void printJson(const nlohmann::json& j) { std::cout << jsonText(j) << std::endl; }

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

std::string didYouMean(const std::string& typed, const std::vector<std::string>& names) {
    // Levenshtein distance (Wagner–Fischer), one row at a time.
    const auto distance = [](const std::string& a, const std::string& b) {
        std::vector<size_t> row(b.size() + 1);
        for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
        for (size_t i = 1; i <= a.size(); ++i) {
            size_t diag = row[0];
            row[0] = i;
            for (size_t j = 1; j <= b.size(); ++j) {
                const size_t up = row[j];
                row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
                diag = up;
            }
        }
        return row[b.size()];
    };
    std::string best;
    size_t bestDistance = std::max<size_t>(2, typed.size() / 3) + 1;
    for (const auto& n : names)
        if (const size_t d = distance(typed, n); d < bestDistance) {
            bestDistance = d;
            best = n;
        }
    return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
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
