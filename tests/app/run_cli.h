#pragma once
// Runs the real `hdrvr` executable for the CLI tests: exit code, stdout and stderr.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace hdrvr::test {

struct CliRun {
    int code = -1;
    std::string out, err;
};

inline CliRun runHdrvr(const std::string& args) {
    namespace fs = std::filesystem;
    const fs::path errFile = fs::temp_directory_path() / ("hdrvr_cli_err_" + std::to_string(::getpid()));
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr " + args + " 2>" + errFile.string();
    CliRun r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(errFile);
    r.err.assign(std::istreambuf_iterator<char>(e), {});
    fs::remove(errFile);
    return r;
}

// A fresh, empty folder under the temporary directory, unique to this process.
inline std::filesystem::path freshTempDir(const std::string& name) {
    namespace fs = std::filesystem;
    fs::path d = fs::temp_directory_path() / ("hdrvr_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

}  // namespace hdrvr::test
