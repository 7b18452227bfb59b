#pragma once
// The command line's view of the libraries' progress reports (hdr/progress.h): one line on stderr,
// redrawn in place, and the cancel that Ctrl+C (SIGINT) or SIGTERM asks for. The viewer's progress
// bar listens to the same reports.
#include "core/progress.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <mutex>
#include <string>

namespace hdrvr::app {

// One progress line written to `out`:
//   render  1536/4096 tiles  37 %  0:03 elapsed, 0:05 left
// redrawn with '\r' at most once per `interval` (the first time one interval after construction,
// so work shorter than that shows nothing), and erased when a stage completes (fraction 1), at
// clear() and at destruction, so what is printed next starts on a clean line. Elapsed and left are
// of the current stage: a new stage name, or a fraction falling back (the same stage run again),
// starts its clock anew. Text beyond `columns − 1` characters is cut (0: no limit), since a line that
// wraps can no longer be redrawn with '\r'. Safe to call from several threads.
class ProgressLine {
public:
    using Clock = std::function<std::chrono::steady_clock::time_point()>;
    explicit ProgressLine(std::ostream& out, Clock clock = &std::chrono::steady_clock::now,
                          std::chrono::milliseconds interval = std::chrono::milliseconds(100), size_t columns = 0);
    ~ProgressLine();
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;

    void report(const ProgressReport& r);
    void clear();  // erase the line if one is shown
    bool shown() const;

    // The line's text for a report `elapsed_s` seconds into its stage (no '\r', no padding).
    static std::string format(const ProgressReport& r, double elapsed_s);
    // Seconds as m:ss, or h:mm:ss from an hour on.
    static std::string formatDuration(double seconds);

private:
    void eraseLocked();

    std::ostream& out_;
    Clock clock_;
    std::chrono::steady_clock::duration interval_;
    size_t columns_;
    mutable std::mutex mutex_;
    std::chrono::steady_clock::time_point lastDraw_, stageStart_;
    std::string stage_;
    double lastFraction_ = 0;
    size_t shownWidth_ = 0;  // characters on the terminal now; 0: nothing shown
};

// Whether the command line draws progress: forced on by --progress, off with --quiet (which wins)
// or for --json output (the JSON stays alone), else only when stderr is a terminal.
bool wantProgressLine(bool forced, bool quiet, bool json, bool stderrIsTerminal);

// From now on SIGINT and SIGTERM ask the work to stop: cancelRequested() turns true, the progress
// callback of cliProgress() returns false, the library throws hdrvr::Cancelled and the command
// exits 5. A second signal, when the work has not stopped, ends the process as the default would.
void cancelOnSignals();
bool cancelRequested();
// Between the steps of a command, where no library reports progress: throws hdrvr::Cancelled once a
// signal asked to stop, as the libraries do when the progress callback says so.
void throwIfCancelled();

// The CLI's progress for the command being run: set up once by main (after parsing), handed to the
// libraries by every subcommand. It always checks cancelRequested(); it draws the line on stderr
// only when `draw`.
void startCliProgress(bool draw);
ProgressCallback cliProgress();
void clearCliProgress();  // before writing to the terminal while work may be shown

}  // namespace hdrvr::app
