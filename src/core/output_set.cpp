#include "core/output_set.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

namespace hdrvr {
namespace fs = std::filesystem;

namespace {

std::atomic<unsigned> gTemporaryCounter{0};
std::atomic<std::uint64_t> gOpenCounter{0};

std::string systemReason(int err) { return std::strerror(err); }

// The staging folders of this process's live output sets, each with its target: a file that cannot
// be written in one is named by its place in the target, which is what the user asked for.
std::mutex gStagingMutex;
std::vector<std::pair<fs::path, fs::path>> gStaging;

std::string shownName(const fs::path& file) {
    std::lock_guard lock(gStagingMutex);
    for (const auto& [staging, target] : gStaging) {
        const fs::path rel = file.lexically_relative(staging);
        if (!rel.empty() && *rel.begin() != "..") return (target / rel).string();
    }
    return file.string();
}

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

AtomicFile::AtomicFile(fs::path file) : file_(std::move(file)), tmp_(uniqueTemporarySibling(file_)) {
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError("cannot write " + shownName(file_) + ": " + systemReason(errno));
    struct stat st {};
    if (::fstat(fd_, &st) == 0) dev_ = st.st_dev;
    openOrder_ = gOpenCounter.fetch_add(1);
}

AtomicFile::~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFile::fail(int err) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    ::unlink(tmp_.c_str());
    tmp_.clear();
    throw OutputError("cannot write " + shownName(file_) + ": " + systemReason(err));
}

void AtomicFile::write(std::string_view bytes) {
    if (fd_ < 0) throw Error("AtomicFile::write after commit or failure: " + file_.string());
    for (size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(n < 0 ? errno : ENOSPC);
        done += size_t(n);
    }
}

void AtomicFile::commit() { commitAs(file_); }

void AtomicFile::commitAs(const fs::path& file) { putInPlace(file, true); }

void AtomicFile::commitSyncedAs(const fs::path& file) { putInPlace(file, false); }

namespace {
// Whether syncfs(2) returns the write-back errors of the file system since the descriptor was opened:
// since Linux 5.8 (commit 735e4ae5ba28, "vfs: track per-sb writeback errors and report them to
// syncfs"); before, it returned 0 whatever write-back met.
bool syncfsReportsErrors() {
    static const bool reports = [] {
        utsname u{};
        int major = 0, minor = 0;
        if (::uname(&u) != 0 || std::sscanf(u.release, "%d.%d", &major, &minor) != 2) return false;
        return major > 5 || (major == 5 && minor >= 8);
    }();
    return reports;
}
}  // namespace

bool AtomicFile::syncFileSystem() {
    if (fd_ < 0) return false;
    return ::syncfs(fd_) == 0 && syncfsReportsErrors();
}

void AtomicFile::putInPlace(const fs::path& file, bool fsyncFirst) {
    if (fd_ < 0) throw Error("AtomicFile::commit twice or after a failure: " + file_.string());
    file_ = file;
    // Space a file system only reserves at write-back (delayed allocation) fails here, not at write().
    if (fsyncFirst && ::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) fail(errno);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail(errno);
    if (std::rename(tmp_.c_str(), file_.c_str()) != 0) fail(errno);
    tmp_.clear();
}

AtomicFileBatch::~AtomicFileBatch() {
    try {
        (void)commit();
    } catch (...) {
        // Out of memory listing the results: the files not put in place go with their temporaries.
    }
    if (flusher_.joinable()) flusher_.join();
}

namespace {
void append(AtomicFileBatch::Committed& to, AtomicFileBatch::Committed&& from) {
    to.files.insert(to.files.end(), std::make_move_iterator(from.files.begin()), std::make_move_iterator(from.files.end()));
    to.errors.insert(to.errors.end(), std::make_move_iterator(from.errors.begin()), std::make_move_iterator(from.errors.end()));
}
}  // namespace

AtomicFileBatch::Committed AtomicFileBatch::add(const fs::path& file, std::string_view bytes) {
    auto f = std::make_unique<AtomicFile>(file);
    f->write(bytes);
    return add(std::move(f), file);
}

AtomicFileBatch::Committed AtomicFileBatch::add(std::unique_ptr<AtomicFile> written, const fs::path& file) {
    filling_.files.push_back(std::move(written));
    filling_.names.push_back(file);
    if (filling_.files.size() < maxFiles_) return {};
    Committed done = collect();
    flushing_ = std::move(filling_);
    filling_ = Batch{};
    try {
        flusher_ = std::thread([this] { flushed_ = flush(flushing_); });
    } catch (const std::system_error&) {
        flushed_ = flush(flushing_);  // no thread to be had: flush here
    }
    return done;
}

AtomicFileBatch::Committed AtomicFileBatch::commit() {
    Committed done = collect();
    append(done, flush(filling_));
    return done;
}

AtomicFileBatch::Committed AtomicFileBatch::collect() {
    if (flusher_.joinable()) flusher_.join();
    Committed done = std::move(flushed_);
    flushed_ = Committed{};
    flushing_ = Batch{};
    return done;
}

AtomicFileBatch::Committed AtomicFileBatch::flush(Batch& batch) {
    Committed done;
    if (batch.files.empty()) return done;
    // One flush of the file system for the batch, through the file opened first: opened before any
    // other file of the batch was written, it hears of any write-back error since (see above).
    AtomicFile& first = **std::min_element(batch.files.begin(), batch.files.end(),
                                           [](const auto& a, const auto& b) { return a->openOrder() < b->openOrder(); });
    const bool synced = first.syncFileSystem();
    std::vector<fs::path> folders;
    for (size_t i = 0; i < batch.files.size(); ++i) {
        try {
            AtomicFile& f = *batch.files[i];
            if (synced && f.fileSystem() == first.fileSystem()) f.commitSyncedAs(batch.names[i]);
            else f.commitAs(batch.names[i]);  // each fsync names the file that met the error
            done.files.push_back(batch.names[i]);
            fs::path folder = batch.names[i].parent_path();
            if (folder.empty()) folder = ".";
            if (std::find(folders.begin(), folders.end(), folder) == folders.end()) folders.push_back(std::move(folder));
        } catch (const std::exception& e) {
            done.errors.emplace_back(e.what());
        }
    }
    // The renames made durable: one fsync of each folder (one, for a retrieve) for the batch.
    for (const auto& folder : folders) {
        DirFd dir(folder);
        if (dir.fd < 0 || (::fsync(dir.fd) != 0 && errno != EINVAL && errno != EROFS))
            done.errors.push_back("cannot make the new files in " + shownName(folder) + " durable: " + systemReason(errno));
    }
    batch = Batch{};
    return done;
}

void writeFileAtomically(const fs::path& file, std::string_view bytes) {
    AtomicFile f(file);
    f.write(bytes);
    f.commit();
}

OutputSet::OutputSet(fs::path target, std::string command, bool overwrite)
    : command_(std::move(command)), overwrite_(overwrite) {
    std::error_code ec;
    // Links above the target are resolved; the target itself is looked at as it is (checkTarget
    // refuses a link).
    fs::path given = fs::absolute(target, ec).lexically_normal();
    if (given.filename().empty()) given = given.parent_path();
    const fs::path parent = fs::weakly_canonical(given.parent_path(), ec);
    target_ = (ec || parent.empty() ? given.parent_path() : parent) / given.filename();
    checkTarget();
    fs::create_directories(parent, ec);
    const std::string unique = std::to_string(::getpid()) + "-" + std::to_string(gTemporaryCounter.fetch_add(1));
    staging_ = parent / ("." + target_.filename().string() + ".hdrvr-" + unique + ".staging");
    int besideErr = 0;
    if (ec) besideErr = ec.value();
    else if (::mkdir(staging_.c_str(), 0755) != 0) besideErr = errno;
    if (besideErr == 0) {
        registerStaging();
        return;
    }
    // No write access beside the target (or the target is the file system's root): stage inside it
    // and put the files in place one by one.
    if (fs::is_directory(target_)) {
        staging_ = target_ / (".hdrvr-" + unique + ".staging");
        if (::mkdir(staging_.c_str(), 0755) == 0) {
            stagedInside_ = true;
            registerStaging();
            return;
        }
        const int err = errno;
        staging_.clear();
        throw OutputError("cannot write into output folder " + target_.string() + ": " + systemReason(err));
    }
    staging_.clear();
    throw OutputError("cannot create output folder " + target_.string() + ": " + systemReason(besideErr));
}

std::string OutputSet::otherWriters() const {
    // The other writers' staging folders beside the target (or in it) carry their process ids.
    const std::string prefix = stagedInside_ ? ".hdrvr-" : "." + target_.filename().string() + ".hdrvr-";
    const std::string self = std::to_string(::getpid());
    std::string pids;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(staging_.parent_path(), ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind(prefix, 0) != 0) continue;
        const std::string pid = n.substr(prefix.size(), n.find('-', prefix.size()) - prefix.size());
        if (pid != self && !pid.empty() && pids.find(pid) == std::string::npos) pids += (pids.empty() ? "" : ", ") + pid;
    }
    return pids.empty() ? "" : " (process " + pids + ")";
}

void OutputSet::registerStaging() {
    std::lock_guard lock(gStagingMutex);
    gStaging.emplace_back(staging_, target_);
}

OutputSet::~OutputSet() {
    if (staging_.empty()) return;
    {
        std::lock_guard lock(gStagingMutex);
        std::erase_if(gStaging, [&](const auto& e) { return e.first == staging_; });
    }
    if (committed_) return;
    std::error_code ec;
    fs::remove_all(staging_, ec);
}

bool OutputSet::usableWithoutOverwrite(const fs::path& target, const std::string& command) {
    std::error_code ec;
    const auto st = fs::symlink_status(target, ec);
    if (ec || st.type() == fs::file_type::not_found) return true;
    return st.type() == fs::file_type::directory && holdsOnlyResultOf(target, command, nullptr);
}

void OutputSet::checkTarget() const {
    std::error_code ec;
    const auto st = fs::symlink_status(target_, ec);
    if (ec || st.type() == fs::file_type::not_found) return;
    if (st.type() == fs::file_type::symlink)
        throw OutputError("output folder " + target_.string() + " is a symbolic link (to " +
                          fs::read_symlink(target_, ec).string() +
                          "); hdrvr writes no output through a link: give the folder it points to, or a new one");
    if (st.type() != fs::file_type::directory)
        throw OutputError("output folder " + target_.string() + " exists and is not a folder");
    std::string foreign;
    if (!overwrite_ && !holdsOnlyResultOf(target_, command_, &foreign))
        throw OutputError("output folder " + target_.string() + " is not empty and does not hold an earlier hdrvr " +
                          command_ + " result (it holds '" + foreign +
                          "', among others); choose an empty or new folder, or pass --overwrite to replace its files");
}

void OutputSet::commit(const ProgressCallback& progress) {
    if (committed_) return;
    if (progress && !progress("commit", 0, 1, "sets")) throw Cancelled();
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
            throw OutputError("output folder " + target_.string() + " is busy: another hdrvr process" + otherWriters() +
                              " is writing it; try again when it is done");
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
