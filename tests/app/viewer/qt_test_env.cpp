#include "qt_test_env.h"

#include "app/viewer/main_window.h"
#include "app/viewer/workstation_style.h"
#ifdef HDRVR_VIEWER_VTK
#include "app/viewer/vtk_gl_view.h"
#endif

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <vector>

namespace viewer_test {

namespace {
int argc = 1;
char arg0[] = "viewer_tests";
char* argv[] = {arg0, nullptr};
std::vector<std::unique_ptr<QTemporaryDir>>& dirs() {
    static std::vector<std::unique_ptr<QTemporaryDir>> d;
    return d;
}

class QtEnvironment : public ::testing::Environment {
public:
    void SetUp() override {
        if (!std::getenv("QT_QPA_PLATFORM")) setenv("QT_QPA_PLATFORM", "xcb", 1);
        ASSERT_TRUE(std::getenv("DISPLAY") || std::string(std::getenv("QT_QPA_PLATFORM")) != "xcb")
            << "the viewer's GUI tests need an X server: run them under xvfb-run (ctest label 'xserver')";
#ifdef HDRVR_VIEWER_VTK
        hdrvr::viewer::setHostedViewSurfaceFormat();  // before the QApplication
#endif
        app_ = std::make_unique<QApplication>(argc, argv);
        hdrvr::viewer::applyWorkstationStyle(*app_);
        QApplication::setOrganizationName("hdrvr-test");
        QApplication::setApplicationName("hdrvr-viewer-test");
        QStandardPaths::setTestModeEnabled(true);
        settings_ = std::make_unique<QTemporaryDir>();
        QSettings::setDefaultFormat(QSettings::IniFormat);
        QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings_->path());
    }
    void TearDown() override {
        dirs().clear();
        app_.reset();
    }

private:
    std::unique_ptr<QApplication> app_;
    std::unique_ptr<QTemporaryDir> settings_;
};

// Every test starts from empty preferences (a window closed by one test saves its settings).
class ClearSettings : public ::testing::EmptyTestEventListener {
    void OnTestStart(const ::testing::TestInfo&) override {
        if (QCoreApplication::instance()) QSettings().clear();
    }
};

[[maybe_unused]] ::testing::Environment* const env = ::testing::AddGlobalTestEnvironment(new QtEnvironment);
[[maybe_unused]] const bool listener = [] {
    ::testing::UnitTest::GetInstance()->listeners().Append(new ClearSettings);
    return true;
}();
}  // namespace

EventLoopGaps::EventLoopGaps(int intervalMs) {
    timer_.setInterval(intervalMs);
    QObject::connect(&timer_, &QTimer::timeout, [this] {
        const double now = elapsedMs();
        if (last_ >= 0) longest_ = std::max(longest_, now - last_);
        last_ = now;
        ++ticks_;
    });
}

void EventLoopGaps::start() {
    clock_.start();
    timer_.start();
}

void EventLoopGaps::stop() { timer_.stop(); }

bool waitFor(const std::function<bool()>& done, int ms) {
    QElapsedTimer t;
    t.start();
    while (!done()) {
        if (t.elapsed() > ms) return false;
        QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    }
    return true;
}

bool waitForFullRender(hdrvr::viewer::MainWindow& w, int ms) {
    return waitFor([&] {
        auto o = w.lastOutput();
        return o && !o->preview && !w.rendering() && o->id == w.latestRenderId();
    }, ms);
}

QString artifactPath(const QString& name) {
    QDir().mkpath(HDRVR_ARTIFACTS_DIR);
    return QString(HDRVR_ARTIFACTS_DIR) + "/" + name;
}

QString tempDir() {
    dirs().push_back(std::make_unique<QTemporaryDir>());
    return dirs().back()->path();
}

std::shared_ptr<const hdrvr::viewer::LoadedSeries> loadFirstVolume(const std::filesystem::path& dir) {
    using namespace hdrvr::viewer;
    const ScanResult scan = scanForSeries(dir);
    for (size_t i = 0; i < scan.series.size(); ++i)
        if (scan.series[i].kind == "volume") return std::make_shared<LoadedSeries>(loadScannedSeries(scan, int(i)));
    return nullptr;
}

}  // namespace viewer_test
