#pragma once
// dicom3tools' dciodvfy (an independent reading of the PS3.3 module tables) on one file: the lines
// it prints other than the IOD's name, i.e. its errors and warnings. Needs HDRVR_DCIODVFY, the
// validator's path (found by CMake; dicom3tools is a build dependency).
#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace hdrvr::test {

inline std::vector<std::string> dciodvfyFindings(const std::filesystem::path& file, const std::string& iodName) {
    const std::string cmd = std::string(HDRVR_DCIODVFY) + " '" + file.string() + "' 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return {"cannot run " + cmd};
    std::string out;
    std::array<char, 4096> buf;
    size_t got;
    while ((got = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), got);
    ::pclose(p);
    std::vector<std::string> findings;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);)
        if (!line.empty() && line != iodName) findings.push_back(line);
    return findings;
}

}  // namespace hdrvr::test
