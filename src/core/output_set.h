#pragma once
// A command's whole output folder written as one set: every file goes into a private staging
// folder on the same file system (unique per process), and commit() puts the set in place at once —
// the staging folder swapped with the target (renameat2 RENAME_EXCHANGE), or, where the target
// cannot be swapped (a mount point, ".", no write access to its parent), file by file under an
// exclusive lock with report.json last. Until commit() the target is untouched; a set that is not
// committed (an error, a cancel) is removed with everything in it. Nothing is written through a
// symlink: files are created in the staging folder and renamed, which replaces a link, never its
// target. A target that is itself a symlink is refused: writing the set would replace what the link
// points to.
//
// The overwrite rule: a target that does not exist or is empty is used; one that holds an earlier
// result of the same command (its marker file names the command) is replaced as a whole (no stale
// files of the earlier set stay); anything else is refused with OutputError unless `overwrite`.
#include "core/error.h"  // OutputError
#include "core/progress.h"

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace hdrvr {

// A file written in parts (a volume too large to hold twice) and put in place whole: the parts go to
// a sibling temporary file unique to this process and call, and commit() renames it over `file` once
// every write, the fsync and the close succeeded — a reader sees the old file or the new one, never a
// part. A link at `file` is replaced, never written through. Not committed (an error, a cancel), the
// temporary file is removed. Failures throw OutputError naming the file (inside an OutputSet's
// staging folder: the file's place in the target) and the system's reason ("No space left on
// device").
class AtomicFile {
public:
    explicit AtomicFile(std::filesystem::path file);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    void write(std::string_view bytes);
    void commit();
    // commit() under another name in the same folder: for a file whose name is known only once it
    // is written (a retrieved DICOM instance, named by the SOP Instance UID inside it).
    void commitAs(const std::filesystem::path& file);
    // Where the bytes are until committed (to read them back before choosing the name).
    const std::filesystem::path& temporaryPath() const { return tmp_; }

    // syncfs(2) of the file system the file is on. True when it reported no write-back error that
    // happened since this file was opened: every byte written to that file system since then (this
    // file's and any opened after it) is on disk. Linux reports such errors from syncfs since 5.8;
    // on older kernels this is always false (syncfs still runs).
    bool syncFileSystem();
    // The file system the file is on (st_dev).
    dev_t fileSystem() const { return dev_; }
    // Increases with each AtomicFile opened in this process, in the order of the opens.
    std::uint64_t openOrder() const { return openOrder_; }
    // commitAs() without the fsync: for bytes a syncFileSystem() that returned true has made
    // durable (that of this file, or of one on the same file system opened before it).
    void commitSyncedAs(const std::filesystem::path& file);

private:
    [[noreturn]] void fail(int err);
    void putInPlace(const std::filesystem::path& file, bool fsyncFirst);
    std::filesystem::path file_, tmp_;
    int fd_ = -1;
    dev_t dev_ = 0;
    std::uint64_t openOrder_ = 0;
};

// Many files, each put in place as an AtomicFile, made durable together: add() writes a file's
// temporary sibling at once (or takes one written already); every `maxFiles` files the batch is
// flushed on a thread of its own (one syncfs for the file system, then each file's close and
// rename, then one fsync of the folder for the renames) while the next batch fills, and commit() —
// also run by the destructor — flushes what is left. On ext4 every fsync of a new file forces a
// journal commit of its own (~17 ms a file on the development machine, 1024 instances of a C-GET
// 23 s against getscu's 6.8 s, which does not sync at all), and even after a syncfs each file's
// fsync still asks the disk to flush its cache (~0.3 ms a file); one syncfs through the batch's
// file opened first (Linux ≥ 5.8 reports any write-back error since that file was opened) makes all
// of the batch durable, so no file is fsynced on its own unless the syncfs reported an error or the kernel
// cannot say (then each file's fsync finds which). A reader sees each file whole or not at all;
// what add() and commit() hand back as in place is durable, name included; a crash loses at most
// the files of the batches not yet handed back, never leaves a part of one. One caller at a time.
class AtomicFileBatch {
public:
    explicit AtomicFileBatch(std::size_t maxFiles = 64) : maxFiles_(maxFiles) {}
    // Commits what was added (failures dropped: their temporary files are removed).
    ~AtomicFileBatch();
    AtomicFileBatch(const AtomicFileBatch&) = delete;
    AtomicFileBatch& operator=(const AtomicFileBatch&) = delete;

    struct Committed {
        std::vector<std::filesystem::path> files;  // put in place
        std::vector<std::string> errors;           // OutputError texts of those that could not be
    };
    // Throws OutputError naming the file when its temporary sibling cannot be written. Returns what
    // earlier batches put in place since the last call that returned it.
    Committed add(const std::filesystem::path& file, std::string_view bytes);
    // The same for a file written already (streamed in parts): `written` is put in place as `file`.
    Committed add(std::unique_ptr<AtomicFile> written, const std::filesystem::path& file);
    // Puts every added file in place; returns what was put in place since the last return.
    Committed commit();
    std::size_t pending() const { return filling_.files.size(); }  // added, not yet handed to a flush

private:
    struct Batch {
        std::vector<std::unique_ptr<AtomicFile>> files;
        std::vector<std::filesystem::path> names;
    };
    static Committed flush(Batch& batch);
    Committed collect();  // waits for the flush in flight; its result
    std::size_t maxFiles_;
    Batch filling_, flushing_;
    std::thread flusher_;
    Committed flushed_;
};

// The whole of `bytes` written to `file` as one AtomicFile.
void writeFileAtomically(const std::filesystem::path& file, std::string_view bytes);
// A sibling temporary name for `file`, unique to this process and call: ".NAME.PID.N.tmp".
std::filesystem::path uniqueTemporarySibling(const std::filesystem::path& file);

class OutputSet {
public:
    // `command` names the kind of result ("render", "present", …) for the overwrite rule. Creates the
    // staging folder; throws OutputError when the target is a file, or refused by the rule (checked
    // again at commit), or the staging folder cannot be made.
    OutputSet(std::filesystem::path target, std::string command, bool overwrite);
    ~OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    // Where to write the set's file `name` before commit().
    std::filesystem::path path(std::string_view name) const { return staging_ / std::string(name); }
    const std::filesystem::path& staging() const { return staging_; }
    const std::filesystem::path& target() const { return target_; }

    // Puts the set in place (see above). Throws OutputError ("folder busy" when another process holds
    // the target's lock for longer than a few seconds); the target then holds what it held before.
    // A cancel asked through `progress` before the set goes in place throws Cancelled instead: work
    // that was cancelled while its last files were written leaves no result.
    void commit(const ProgressCallback& progress = {});

    // Whether `target` may be written without overwrite: it does not exist, is an empty folder or
    // holds an earlier result of `command` (the rule above). For an interface that asks first.
    static bool usableWithoutOverwrite(const std::filesystem::path& target, const std::string& command);

    // The marker file that names the command whose result a folder holds.
    static constexpr const char* kMarker = ".hdrvr-result";

private:
    void checkTarget() const;
    void registerStaging();
    std::string otherWriters() const;
    std::filesystem::path target_, staging_;
    std::string command_;
    bool overwrite_, committed_ = false, stagedInside_ = false;
};

}  // namespace hdrvr
