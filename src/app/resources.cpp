#include "app/resources.h"

#include <cstdlib>
#include <string>

#ifndef HDRVR_SOURCE_RESOURCES
#define HDRVR_SOURCE_RESOURCES ""
#endif

namespace hdrvr::app {
namespace fs = std::filesystem;

namespace {
fs::path executableDir() {
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : p.parent_path();
}
}  // namespace

fs::path resourceFolder() {
    std::error_code ec;
    const fs::path installed = executableDir() / ".." / "share" / "hdrvr";
    if (fs::is_directory(installed / "displays", ec)) return fs::weakly_canonical(installed, ec);
    return fs::path(HDRVR_SOURCE_RESOURCES);
}

std::vector<fs::path> displayFolders() {
    std::vector<fs::path> out;
    if (const char* p = std::getenv("HDRVR_DISPLAY_PATH")) {
        std::string s(p);
        size_t start = 0;
        while (start <= s.size()) {
            const size_t end = s.find(':', start);
            const std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
            if (!part.empty()) out.emplace_back(part);
            if (end == std::string::npos) break;
            start = end + 1;
        }
    }
    if (fs::path user = userConfigFolder("displays"); !user.empty()) out.push_back(std::move(user));
    out.emplace_back("/etc/hdrvr/displays");
    out.push_back(resourceFolder() / "displays");
    return out;
}

fs::path userConfigFolder(const std::string& kind) {
    if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return fs::path(x) / "hdrvr" / kind;
    if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".config" / "hdrvr" / kind;
    return {};
}

std::vector<PresetFolder> presetFolders() {
    std::vector<PresetFolder> out;
    if (fs::path user = userConfigFolder("presets"); !user.empty()) out.push_back({std::move(user), "user"});
    out.push_back({resourceFolder() / "presets", "built-in"});
    return out;
}

fs::path manualFile() {
    std::error_code ec;
    const fs::path installed = executableDir() / ".." / "share" / "hdrvr" / "manual" / "README.md";
    if (fs::is_regular_file(installed, ec)) return fs::weakly_canonical(installed, ec);
    return fs::path(HDRVR_SOURCE_RESOURCES).parent_path() / "README.md";
}

std::vector<fs::path> pacsConfigFiles() {
    std::vector<fs::path> files = {"/etc/hdrvr/pacs.json"};
    if (fs::path user = userConfigFolder(""); !user.empty()) files.push_back(user / "pacs.json");
    return files;
}

}  // namespace hdrvr::app
