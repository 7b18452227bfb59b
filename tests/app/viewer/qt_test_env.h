#pragma once
// Shared helpers for the viewer's GUI tests: one QApplication for the test binary (xcb, an X server
// is required: the suite runs under xvfb-run), settings in a private folder, artifact paths.
#include "app/viewer/volume_import.h"  // LoadedSeries

#include <QElapsedTimer>
#include <QString>
#include <QTimer>

#include <filesystem>
#include <functional>
#include <memory>

namespace hdrvr::viewer {
class MainWindow;
}

namespace viewer_test {

// Processes events until `done` holds or `ms` pass; returns whether it held.
bool waitFor(const std::function<bool()>& done, int ms = 60000);
// Waits until the window shows the full-quality result of its latest render request.
bool waitForFullRender(hdrvr::viewer::MainWindow& w, int ms = 60000);
// build/artifacts/<name>, the folder created.
QString artifactPath(const QString& name);
// The first volume series found in `dir` (series browser, then loader), or null.
std::shared_ptr<const hdrvr::viewer::LoadedSeries> loadFirstVolume(const std::filesystem::path& dir);
// A fresh temporary folder for one test (removed at exit).
QString tempDir();

// The event loop's longest pause between start() and stop(): a timer asking for a tick every
// `intervalMs`. Work done on the GUI thread stalls it for as long as the work takes.
class EventLoopGaps {
public:
    explicit EventLoopGaps(int intervalMs = 5);
    void start();
    void stop();
    double longestGapMs() const { return longest_; }
    int ticks() const { return ticks_; }
    double elapsedMs() const { return double(clock_.nsecsElapsed()) * 1e-6; }  // since start()

private:
    QTimer timer_;
    QElapsedTimer clock_;
    double longest_ = 0, last_ = -1;
    int ticks_ = 0;
};

}  // namespace viewer_test
