// What the output paths put on an X screen, read back from the screen itself (GetImage on the root
// window through xcb): the binary starts its own Xvfb at the depth it is given (--depth=30 or 24),
// shows drive images with `hdrvr-viewer --show` and the phantom's PQ frame through F11, and asserts
// the codes bit for bit — 10-bit codes exact on a depth-30 screen, the documented ordered dither
// (hdr/screen_levels.h) on a depth-24 one.
#include "qt_test_env.h"

#include "app/viewer/display_image.h"
#include "app/viewer/main_window.h"
#include "app/viewer/output_window.h"
#include "app/viewer/pattern_window.h"

#include "hdr/calibration/calibration.h"
#include "hdr/io/image_io.h"
#include "hdr/display/present.h"
#include "hdr/display/screen_levels.h"

#include <QAction>
#include <QApplication>
#include <QScreen>
#include <QTest>

#include <gtest/gtest.h>
#include <xcb/xcb.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <poll.h>
#include <string>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace hdrvr;
using namespace hdrvr::viewer;
namespace fs = std::filesystem;

namespace {

int gDepth = 30;
constexpr int kScreenW = 1280, kScreenH = 800;

// The root window's pixels, decoded through its visual's masks: each channel in the visual's bits.
struct Grab {
    int width = 0, height = 0, bits = 8;
    std::vector<std::uint16_t> r, g, b;
    std::uint16_t at(const std::vector<std::uint16_t>& c, int x, int y) const { return c[size_t(y) * width + x]; }
};

int lowBit(std::uint32_t m) { return m ? __builtin_ctz(m) : 0; }

Grab grabRoot(int x, int y, int w, int h) {
    Grab out;
    std::unique_ptr<xcb_connection_t, void (*)(xcb_connection_t*)> c(xcb_connect(nullptr, nullptr), &xcb_disconnect);
    if (!c || xcb_connection_has_error(c.get())) return out;
    const xcb_screen_t* s = xcb_setup_roots_iterator(xcb_get_setup(c.get())).data;
    const xcb_visualtype_t* visual = nullptr;
    for (auto d = xcb_screen_allowed_depths_iterator(s); d.rem && !visual; xcb_depth_next(&d))
        for (auto v = xcb_depth_visuals_iterator(d.data); v.rem; xcb_visualtype_next(&v))
            if (v.data->visual_id == s->root_visual) visual = v.data;
    if (!visual) return out;
    auto* reply = xcb_get_image_reply(
        c.get(), xcb_get_image(c.get(), XCB_IMAGE_FORMAT_Z_PIXMAP, s->root, std::int16_t(x), std::int16_t(y), std::uint16_t(w), std::uint16_t(h), ~0u),
        nullptr);
    if (!reply) return out;
    const auto* px = reinterpret_cast<const std::uint32_t*>(xcb_get_image_data(reply));
    const int n = xcb_get_image_data_length(reply) / 4;
    out.width = w;
    out.height = h;
    out.bits = visual->bits_per_rgb_value;
    for (int i = 0; i < std::min(n, w * h); ++i) {
        out.r.push_back(std::uint16_t((px[i] & visual->red_mask) >> lowBit(visual->red_mask)));
        out.g.push_back(std::uint16_t((px[i] & visual->green_mask) >> lowBit(visual->green_mask)));
        out.b.push_back(std::uint16_t((px[i] & visual->blue_mask) >> lowBit(visual->blue_mask)));
    }
    std::free(reply);
    return out;
}

// Counts the pixels of the grab that differ from `want` (one value per pixel, grey in R, G and B),
// reporting the first few.
int mismatches(const Grab& g, const std::vector<std::uint16_t>& want, std::string* first = nullptr) {
    int bad = 0;
    for (size_t i = 0; i < want.size() && i < g.r.size(); ++i)
        if (g.r[i] != want[i] || g.g[i] != want[i] || g.b[i] != want[i]) {
            if (first && bad < 5)
                *first += " (" + std::to_string(i % g.width) + "," + std::to_string(i / g.width) + "): " + std::to_string(g.r[i]) + "/" +
                          std::to_string(g.g[i]) + "/" + std::to_string(g.b[i]) + " not " + std::to_string(want[i]) + ";";
            ++bad;
        }
    if (g.r.size() < want.size()) bad += int(want.size() - g.r.size());
    return bad;
}

// What a w × h window of `codeBits` codes centred on the screen should leave there.
std::vector<std::uint16_t> expectedLevels(const std::vector<std::uint16_t>& codes, int w, int h, int codeBits) {
    const int screenBits = gDepth >= 30 ? 10 : 8;
    return toScreenLevels(codes, w, h, codeBits, screenImageBits(codeBits, screenBits) == 10 ? 10 : 8, ScreenDither::Ordered);
}

// `hdrvr-viewer --show FILE ARGS` as a child on this test's X server; killed when the test ends.
struct ShowProcess {
    pid_t pid = -1;
    fs::path out;
    ShowProcess(const fs::path& png, const std::string& args) {
        out = fs::temp_directory_path() / ("hdrvr_show_" + std::to_string(::getpid()) + ".txt");
        const std::string cmd = "exec " + std::string(HDRVR_BIN_DIR) + "/hdrvr-viewer --show '" + png.string() + "' " + args +
                                " >'" + out.string() + "' 2>&1";
        pid = ::fork();
        if (pid == 0) {
            ::prctl(PR_SET_PDEATHSIG, SIGTERM);
            ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
    }
    bool running() const { return pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0; }
    std::string output() const {
        std::ifstream in(out);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }
    ~ShowProcess() {
        if (pid > 0) {
            ::kill(pid, SIGTERM);
            ::waitpid(pid, nullptr, 0);
        }
        fs::remove(out);
    }
};

// Reads the centred w × h region until it holds `want` or `ms` pass (the child paints when it
// is ready); returns the last grab.
Grab waitForRegion(int w, int h, const std::vector<std::uint16_t>& want, int ms, const ShowProcess* child = nullptr) {
    const int x0 = (kScreenW - w) / 2, y0 = (kScreenH - h) / 2;
    Grab g;
    for (int t = 0; t < ms; t += 100) {
        QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
        g = grabRoot(x0, y0, w, h);
        if (mismatches(g, want) == 0) return g;
        if (child && !child->running()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(80));
    }
    return g;
}

class ScreenReadback : public ::testing::Test {
protected:
    void SetUp() override {
        ASSERT_TRUE(QGuiApplication::primaryScreen());
        ASSERT_EQ(QGuiApplication::primaryScreen()->depth(), gDepth) << "the test's own Xvfb did not start at depth " << gDepth;
        ASSERT_EQ(QGuiApplication::primaryScreen()->geometry(), QRect(0, 0, kScreenW, kScreenH));
        dir_ = viewer_test::tempDir().toStdString();
    }
    fs::path dir_;
};

// Every 10-bit code, each in one column, 16 rows.
std::vector<std::uint16_t> ramp(int& w, int& h) {
    w = 1024;
    h = 16;
    std::vector<std::uint16_t> c(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) c[size_t(y) * w + x] = std::uint16_t(x);
    return c;
}

TEST_F(ScreenReadback, ShowPutsEveryTenBitCodeOnTheScreen) {
    int w = 0, h = 0;
    const auto codes = ramp(w, h);
    std::vector<std::uint16_t> samples(codes.size());
    for (size_t i = 0; i < codes.size(); ++i) samples[i] = std::uint16_t(codes[i] << 6);  // as present writes pq.png
    writePng16(dir_ / "ramp.png", w, h, 1, samples, {10, {}});
    ShowProcess show(dir_ / "ramp.png", "--screen 0 --profile hdr10-pq-1000");
    const auto want = expectedLevels(codes, w, h, 10);
    const Grab g = waitForRegion(w, h, want, 30000, &show);
    std::string first;
    EXPECT_EQ(mismatches(g, want, &first), 0) << "depth " << gDepth << ":" << first << "\n" << show.output();
    EXPECT_EQ(g.bits, gDepth >= 30 ? 10 : 8);
    EXPECT_NE(show.output().find(gDepth >= 30 ? "10 of 10 bits reach this screen" : "8 of 10 bits reach this screen"), std::string::npos)
        << show.output();
    if (gDepth < 30) {
        // The dither, not truncation: the ramp's codes 513 and 514 are different mixtures of 128 and 129.
        EXPECT_NE(show.output().find("ordered dither"), std::string::npos) << show.output();
        int mixed = 0;
        for (int x = 0; x < w; ++x) mixed += g.at(g.r, x, 0) != g.at(g.r, x, 1);
        EXPECT_GT(mixed, 100) << "an ordered dither changes level from row to row in most columns";
    }
}

// --show ends on Esc: its window closes (and the application with its last window).
TEST_F(ScreenReadback, EscapeClosesTheShowWindow) {
    OutputWindow win;
    win.setCodes({0, 512, 1023, 4}, 2, 2, 10);
    win.showOn(QGuiApplication::primaryScreen());
    ASSERT_TRUE(viewer_test::waitFor([&] { return win.isVisible(); }, 10000));
    EXPECT_TRUE(QApplication::quitOnLastWindowClosed());
    QTest::keyClick(&win, Qt::Key_Escape);
    EXPECT_FALSE(win.isVisible());
}

TEST_F(ScreenReadback, ShowKeepsEightBitDriveImagesAsTheyAre) {
    std::vector<std::uint8_t> codes(256 * 4);
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = std::uint8_t(i % 256);
    writePng8(dir_ / "ramp8.png", 256, 4, 1, codes);
    ShowProcess show(dir_ / "ramp8.png", "--screen 0");
    // The server widens 8 bits to the screen's by repeating them (v·4 + v/64 on depth 30).
    const std::vector<std::uint16_t> c16(codes.begin(), codes.end());
    const auto want = toScreenLevels(c16, 256, 4, 8, gDepth >= 30 ? 10 : 8, ScreenDither::Nearest);
    const Grab g = waitForRegion(256, 4, want, 30000, &show);
    std::string first;
    EXPECT_EQ(mismatches(g, want, &first), 0) << first << "\n" << show.output();
}

TEST_F(ScreenReadback, F11PutsThePhantomsPqFrameOnTheScreenAsPresentComputedIt) {
    MainWindow w;
    w.setRenderSize(192);
    w.setProfile("hdr10-pq-1000");
    w.show();
    w.openDefaultVolume();
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    // The View menu's F11 action: what the key does.
    QAction* f11 = nullptr;
    for (QAction* a : w.findChildren<QAction*>())
        if (a->shortcut() == QKeySequence(Qt::Key_F11)) f11 = a;
    ASSERT_TRUE(f11);
    f11->trigger();
    OutputWindow* out = w.outputWindow();
    ASSERT_TRUE(out);
    ASSERT_TRUE(viewer_test::waitFor([&] { return out->codeBits() == 10 && !out->image().isNull(); }, 60000));
    // What present computes for this frame, through its own files.
    w.savePresentOutputs(QString::fromStdString((dir_ / "present").string()));
    const PngImage pq = readPng(dir_ / "present" / "pq.png");
    std::vector<std::uint16_t> codes(pq.samples.size());
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = std::uint16_t(pq.samples[i] >> 6);
    const auto want = expectedLevels(codes, pq.width, pq.height, 10);
    const Grab g = waitForRegion(pq.width, pq.height, want, 30000);
    std::string first;
    EXPECT_EQ(mismatches(g, want, &first), 0) << "depth " << gDepth << ":" << first;
    // The phantom's head is in it: many different codes arrive.
    std::vector<bool> seen(1024);
    int distinct = 0;
    for (auto v : g.r) distinct += !seen[v] && (seen[v] = true);
    EXPECT_GT(distinct, 100);
    EXPECT_TRUE(w.outputStatus().contains(gDepth >= 30 ? "10 of 10 bits" : "8 of 10 bits")) << w.outputStatus().toStdString();

    // The viewer's pq.png says what it is (cICP: BT.2020, PQ, full range).
    bool cicp = false;
    for (const auto& c : readPngChunks(dir_ / "present" / "pq.png")) cicp |= c.type == "cICP" && c.data == std::vector<std::uint8_t>{9, 16, 0, 1};
    EXPECT_TRUE(cicp);

    // A medical display's 10-bit grey DDLs through the same window: exactly display.png's levels.
    w.setProfile("lcd-medical-800");
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    w.savePresentOutputs(QString::fromStdString((dir_ / "medical").string()));
    const PngImage grey = readPng(dir_ / "medical" / "display.png");
    ASSERT_EQ(grey.significant_bits, 10);
    std::vector<std::uint16_t> ddl(grey.samples.size());
    for (size_t i = 0; i < ddl.size(); ++i) ddl[i] = std::uint16_t(grey.samples[i] >> 6);
    const auto wantGrey = expectedLevels(ddl, grey.width, grey.height, 10);
    const Grab gm = waitForRegion(grey.width, grey.height, wantGrey, 30000);
    first.clear();
    EXPECT_EQ(mismatches(gm, wantGrey, &first), 0) << "lcd-medical-800 at depth " << gDepth << ":" << first;
    int above255 = 0;
    for (auto v : ddl) above255 += v > 255;
    EXPECT_GT(above255, 100) << "the frame uses DDLs that 8 bits would not hold";

    // The PQ file through --show, after the window is closed.
    out->close();
    QCoreApplication::processEvents();
    ShowProcess show(dir_ / "present" / "pq.png", "--screen 0");
    const Grab g2 = waitForRegion(pq.width, pq.height, want, 30000, &show);
    first.clear();
    EXPECT_EQ(mismatches(g2, want, &first), 0) << "--show pq.png:" << first << "\n" << show.output();
}

TEST_F(ScreenReadback, TenBitGreyDdlsReachTheScreenThroughTheCalibrationPattern) {
    PatternWindow pat;
    pat.showOn(QGuiApplication::primaryScreen());
    for (int ddl : {0, 1, 2, 3, 513, 514, 1022, 1023}) {
        pat.setLevel(ddl, 1023, 1, 1);
        pat.repaint();
        const int want = gDepth >= 30 ? ddl : nearestGrey8(ddl, 1023);
        ASSERT_TRUE(viewer_test::waitFor([&] {
            const Grab g = grabRoot(kScreenW / 2, kScreenH / 2, 1, 1);
            return !g.r.empty() && g.r[0] == want && g.g[0] == want && g.b[0] == want;
        }, 10000)) << "DDL " << ddl << " at depth " << gDepth << ": the patch centre reads "
                   << [] { const Grab g = grabRoot(kScreenW / 2, kScreenH / 2, 1, 1); return g.r.empty() ? -1 : int(g.r[0]); }();
        EXPECT_EQ(pat.exact(), gDepth >= 30);
    }
    EXPECT_TRUE(pat.cornerText().contains(gDepth >= 30 ? "10 of 10 bits reach this screen" : "8 of 10 bits reach this screen"))
        << pat.cornerText().toStdString();
}

TEST_F(ScreenReadback, ADualModulationPanelAndItsBacklightReachTheScreenInTheirEncodings) {
    MainWindow w;
    w.setRenderSize(128);
    w.setProfile("hdr-led-8500");  // 8-bit panel, 12-bit backlight in rg16
    w.show();
    w.openDefaultVolume();
    ASSERT_TRUE(viewer_test::waitForFullRender(w));
    OutputWindow* bl = w.openBacklightWindow(0);
    ASSERT_TRUE(viewer_test::waitFor([&] { return !bl->image().isNull(); }, 60000));
    const DisplayFrame f = presentFrame(w.lastOutput()->result.luminance, w.profile());
    const Backlight& spec = *w.profile().spec().backlight;
    const EncodedDrive e = encodeBacklight(f.backlight_drive, f.backlight_cols, f.backlight_rows, spec.drive_bits, spec.encoding);
    ASSERT_EQ(e.channels, 3);
    // Read back, widen back to 8 bits per channel (the top bits of a 10-bit channel), decode.
    const int x0 = (kScreenW - e.width) / 2, y0 = (kScreenH - e.height) / 2;
    std::vector<std::uint16_t> back;
    ASSERT_TRUE(viewer_test::waitFor([&] {
        const Grab g = grabRoot(x0, y0, e.width, e.height);
        if (g.r.size() != size_t(e.width) * e.height) return false;
        EncodedDrive read = e;
        const int drop = g.bits - 8;
        for (size_t i = 0; i < g.r.size(); ++i) {
            read.samples[3 * i] = std::uint16_t(g.r[i] >> drop);
            read.samples[3 * i + 1] = std::uint16_t(g.g[i] >> drop);
            read.samples[3 * i + 2] = std::uint16_t(g.b[i] >> drop);
        }
        back = decodeBacklight(read, spec.drive_bits, spec.encoding);
        return back == f.backlight_drive;
    }, 30000)) << "the 12-bit backlight drive did not come back from the screen";
    bl->close();
    // The 8-bit panel: exact on either depth (the server widens it by repeating bits).
    OutputWindow* out = w.openOutputWindow(0);
    ASSERT_TRUE(viewer_test::waitFor([&] { return !out->image().isNull(); }, 60000));
    const auto want = toScreenLevels(f.panel_drive, f.width, f.height, 8, gDepth >= 30 ? 10 : 8, ScreenDither::Nearest);
    const Grab g = waitForRegion(f.width, f.height, want, 30000);
    std::string first;
    EXPECT_EQ(mismatches(g, want, &first), 0) << first;
    out->close();
}

// Starts `Xvfb -displayfd` at the requested depth; returns its pid and sets DISPLAY.
pid_t startXvfb(int depth) {
    int fds[2];
    if (::pipe(fds) != 0) return -1;
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        ::close(fds[0]);
        const std::string fd = std::to_string(fds[1]);
        const std::string screen = std::to_string(kScreenW) + "x" + std::to_string(kScreenH) + "x" + std::to_string(depth);
        ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(), "-nolisten", "tcp", "-noreset",
                 static_cast<char*>(nullptr));
        ::_exit(127);
    }
    ::close(fds[1]);
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    char ch = 0;
    while (::poll(&p, 1, 20000) > 0 && ::read(fds[0], &ch, 1) == 1 && ch != '\n') number += ch;
    ::close(fds[0]);
    if (number.empty()) {
        ::kill(pid, SIGTERM);
        return -1;
    }
    ::setenv("DISPLAY", (":" + number).c_str(), 1);
    ::unsetenv("XAUTHORITY");
    return pid;
}

}  // namespace

int main(int argc, char** argv) {
    bool listing = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a.rfind("--depth=", 0) == 0) gDepth = std::atoi(a.c_str() + 8);
        if (a.find("list_tests") != std::string::npos) listing = true;
    }
    ::testing::InitGoogleTest(&argc, argv);
    pid_t xvfb = -1;
    if (!listing) {
        if (gDepth != 24 && gDepth != 30) {
            std::fprintf(stderr, "screen_readback_tests: --depth=%d; expected 24 or 30\n", gDepth);
            return 2;
        }
        xvfb = startXvfb(gDepth);
        if (xvfb < 0) {
            std::fprintf(stderr, "screen_readback_tests: could not start Xvfb at depth %d\n", gDepth);
            return 2;
        }
    }
    const int rc = RUN_ALL_TESTS();
    if (xvfb > 0) {
        ::kill(xvfb, SIGTERM);
        ::waitpid(xvfb, nullptr, 0);
    }
    return rc;
}
