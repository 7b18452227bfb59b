#include "hdr/output_set.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hdrvr {
namespace fs = std::filesystem;

namespace {

std::atomic<unsigned> gTemporaryCounter{0};

std::string systemReason(int err) { return std::strerror(err); }

// A directory file descriptor closed on scope exit.
struct DirFd {
    int fd = -1;
    explicit DirFd(const fs::path& dir) : fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {}
    ~DirFd() {
        if (fd >= 0) ::close(fd);
    }
    DirFd(const DirFd&) = delete;
    DirFd& operator=(const DirFd&) = delete;
};

bool holdsOnlyResultOf(const fs::path& dir, const std::string& command, std::string* firstForeign) {
    std::error_code ec;
    bool empty = true;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        empty = false;
        if (firstForeign && firstForeign->empty()) *firstForeign = e.path().filename().string();
    }
    if (empty) return true;
    FILE* f = std::fopen((dir / OutputSet::kMarker).c_str(), "rb");
    if (!f) return false;
    char buf[64] = {};
    const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    std::string text(buf, n);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    return text == command;
}

}  // namespace

fs::path uniqueTemporarySibling(const fs::path& file) {
    return file.parent_path() / ("." + file.filename().string() + "." + std::to_string(::getpid()) + "." +
                                 std::to_string(gTemporaryCounter.fetch_add(1)) + ".tmp");
}

void writeFileAtomically(const fs::path& file, std::string_view bytes) {
    const fs::path tmp = uniqueTemporarySibling(file);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) throw OutputError("cannot write " + file.string() + ": " + systemReason(errno));
    const auto fail = [&](int err) {
        ::close(fd);
        ::unlink(tmp.c_str());
        throw OutputError("cannot write " + file.string() + ": " + systemReason(err));
    };
    for (size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(n < 0 ? errno : ENOSPC);
        done += size_t(n);
    }
    if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) fail(errno);  // EINVAL: /dev-like targets
    if (::close(fd) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        throw OutputError("cannot write " + file.string() + ": " + systemReason(err));
    }
    if (std::rename(tmp.c_str(), file.c_str()) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        throw OutputError("cannot write " + file.string() + ": " + systemReason(err));
    }
}

OutputSet::OutputSet(fs::path target, std::string command, bool overwrite)
    : command_(std::move(command)), overwrite_(overwrite) {
    std::error_code ec;
    // A target given as a link to a folder means that folder.
    target_ = fs::weakly_canonical(fs::absolute(target, ec), ec);
    if (ec || target_.empty()) target_ = fs::absolute(target).lexically_normal();
    if (target_.filename().empty()) target_ = target_.parent_path();
    checkTarget();
    const fs::path parent = target_.parent_path();
    fs::create_directories(parent, ec);
    const std::string unique = std::to_string(::getpid()) + "-" + std::to_string(gTemporaryCounter.fetch_add(1));
    staging_ = parent / ("." + target_.filename().string() + ".hdrvr-" + unique + ".staging");
    if (::mkdir(staging_.c_str(), 0755) == 0) return;
    const int besideErr = errno;
    // No write access beside the target (or the target is the file system's root): stage inside it
    // and put the files in place one by one.
    if (fs::is_directory(target_)) {
        staging_ = target_ / (".hdrvr-" + unique + ".staging");
        if (::mkdir(staging_.c_str(), 0755) == 0) {
            stagedInside_ = true;
            return;
        }
        throw OutputError("cannot write into output folder " + target_.string() + ": " + systemReason(errno));
    }
    throw OutputError("cannot create output folder " + target_.string() + ": " + systemReason(besideErr));
}

OutputSet::~OutputSet() {
    if (committed_ || staging_.empty()) return;
    std::error_code ec;
    fs::remove_all(staging_, ec);
}

void OutputSet::checkTarget() const {
    std::error_code ec;
    const auto st = fs::symlink_status(target_, ec);
    if (ec || st.type() == fs::file_type::not_found) return;
    if (st.type() != fs::file_type::directory)
        throw OutputError("output folder " + target_.string() + " exists and is not a folder");
    std::string foreign;
    if (!overwrite_ && !holdsOnlyResultOf(target_, command_, &foreign))
        throw OutputError("output folder " + target_.string() + " is not empty and does not hold an earlier hdrvr " +
                          command_ + " result (it holds '" + foreign +
                          "', among others); choose an empty or new folder, or pass --overwrite to replace its files");
}

void OutputSet::commit() {
    if (committed_) return;
    writeFileAtomically(path(kMarker), command_ + "\n");
    // One writer at a time per output location: the lock is on the folder the swap happens in.
    const fs::path lockDir = stagedInside_ ? target_ : target_.parent_path();
    DirFd lock(lockDir);
    if (lock.fd < 0) throw OutputError("cannot lock output folder " + lockDir.string() + ": " + systemReason(errno));
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (::flock(lock.fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR)
            throw OutputError("cannot lock output folder " + lockDir.string() + ": " + systemReason(errno));
        if (Clock::now() > deadline)
            throw OutputError("output folder " + target_.string() + " is busy: another hdrvr process is writing it");
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    checkTarget();  // what is there now, under the lock
    std::error_code ec;
    const bool exists = fs::symlink_status(target_, ec).type() == fs::file_type::directory;
    // --overwrite of a folder with other files keeps those files: that takes the file-by-file way.
    const bool whole = !exists || holdsOnlyResultOf(target_, command_, nullptr);
    if (!stagedInside_ && whole) {
        const unsigned flags = exists ? RENAME_EXCHANGE : RENAME_NOREPLACE;
        if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), flags) == 0) {
            committed_ = true;
            if (exists) fs::remove_all(staging_, ec);  // the earlier set, swapped out
            return;
        }
        if (errno != EINVAL && errno != EBUSY && errno != EXDEV && errno != ENOSYS && errno != EPERM)
            throw OutputError("cannot put output folder " + target_.string() + " in place: " + systemReason(errno));
    }
    // File by file: the earlier result's files go (no stale files), then the new ones, the marker and
    // report.json last.
    fs::create_directories(target_, ec);
    std::vector<fs::path> staged;
    for (const auto& e : fs::directory_iterator(staging_, ec)) staged.push_back(e.path().filename());
    if (whole && exists)
        for (const auto& e : fs::directory_iterator(target_, ec))
            if (e.path() != staging_) fs::remove_all(e.path(), ec);
    const auto last = [](const fs::path& n) { return n == "report.json" ? 2 : n == kMarker ? 1 : 0; };
    std::stable_sort(staged.begin(), staged.end(), [&](const fs::path& a, const fs::path& b) { return last(a) < last(b); });
    for (const auto& name : staged)
        if (std::rename((staging_ / name).c_str(), (target_ / name).c_str()) != 0)
            throw OutputError("cannot write " + (target_ / name).string() + ": " + systemReason(errno));
    committed_ = true;
    fs::remove_all(staging_, ec);
}

}  // namespace hdrvr
