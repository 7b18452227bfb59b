#pragma once
// Runs the real `hdrvr` executable for the CLI tests: exit code, stdout and stderr; stderr in a file
// or on a pseudo-terminal (what a user at a terminal sees).
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <poll.h>
#include <pty.h>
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

// Runs `hdrvr ARGS` with stderr (and stdin) on a pseudo-terminal and stdout on a pipe: `err` is
// everything the terminal received (the pty turns "\n" into "\r\n"). With `signalOnProgress`, that
// signal is sent once the terminal has shown a progress line (a '\r' and a '%'), i.e. mid-work.
inline CliRun runHdrvrOnTerminal(const std::string& args, int signalOnProgress = 0) {
    CliRun r;
    int out[2];
    if (::pipe(out) != 0) return r;
    int master = -1;
    const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
    if (pid < 0) return r;
    if (pid == 0) {
        ::dup2(out[1], STDOUT_FILENO);
        ::close(out[0]);
        ::close(out[1]);
        const std::string cmd = "exec " + std::string(HDRVR_BIN_DIR) + "/hdrvr " + args;
        ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    ::close(out[1]);
    bool signalled = false;
    std::array<char, 4096> buf{};
    pollfd fds[2] = {{master, POLLIN, 0}, {out[0], POLLIN, 0}};
    while (fds[0].fd >= 0 || fds[1].fd >= 0) {
        if (::poll(fds, 2, -1) < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            const ssize_t n = ::read(fds[i].fd, buf.data(), buf.size());
            if (n <= 0) {  // EOF, or EIO on the master once the child has closed the terminal
                ::close(fds[i].fd);
                fds[i].fd = -1;
                continue;
            }
            (i == 0 ? r.err : r.out).append(buf.data(), static_cast<size_t>(n));
        }
        if (signalOnProgress && !signalled && r.err.find('\r') != std::string::npos && r.err.find('%') != std::string::npos) {
            ::kill(pid, signalOnProgress);
            signalled = true;
        }
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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
