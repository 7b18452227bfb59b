#include "hdr/display/dual_modulation.h"
#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/io/image_io.h"
#include "hdr/perception/jnd_error.h"
#include "hdr/display/present.h"
#include "hdr/io/present_io.h"
#include "hdr/io/profile_json.h"
#include "hdr/display/test_images.h"
#include "hdr/display/tone_map.h"
#include "support/jnd_expect.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <unistd.h>

using namespace hdrvr;
namespace fs = std::filesystem;

namespace {
DisplayProfile builtin(const std::string& name) {
    return ProfileLibrary({fs::path(HDRVR_SOURCE_RESOURCES) / "displays"}).load(name);
}

bool allFinite(const Image& img) {
    for (float v : img.data)
        if (!std::isfinite(v)) return false;
    return true;
}

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("hdrvr_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}
}  // namespace

// A smooth HDR image on the projector display is reproduced within 1 JND at p99.
TEST(Present, DualModulationReproducesSmoothImageWithin1JndP99) {
    for (const char* name : {"hdr-projector-2700", "hdr-led-8500"}) {
        const auto p = builtin(name);
        const Image img = syntheticTestImage("smooth", 640, 360);
        const DisplayFrame f = presentFrame(img, p);
        EXPECT_PRED_FORMAT2(test::jndP99Below, f.jnd_error_stats, 1.0) << name;
        EXPECT_PRED_FORMAT2(test::jndMaxBelow, f.jnd_error_stats, 2.0) << name;
        EXPECT_TRUE(allFinite(f.simulated));
        EXPECT_EQ(f.backlight_drive.size(), size_t(f.backlight_cols) * f.backlight_rows);
    }
}

// Sharp bright/dark edges are where dual modulation physically fails (halos): the report shows it,
// and the worst pixel sits next to an edge of the bright bar.
TEST(Present, DualModulationReportsHalosAtSharpEdges) {
    const auto p = builtin("hdr-led-8500");
    Image img(256, 64, 1, 0.06f);
    for (int y = 0; y < 64; ++y)
        for (int x = 120; x < 136; ++x) img.at(x, y) = 2600.0f;  // a 16 px bar, narrower than one LED cell
    // Seetzen's factorization keeps the bar's LEDs on (jnd-optimal dims them a little to shrink the
    // halo; dual_modulation_test.cpp compares the two).
    PresentOptions seetzen;
    seetzen.factorization = FactorizationMethod::Seetzen;
    const DisplayFrame f = presentFrame(img, p, seetzen);
    EXPECT_GT(f.jnd_error_stats.max, 10.0) << "a halo of a sharp edge on a 46x26 LED grid must show";
    EXPECT_GT(f.clipped_pixels, 0u);
    EXPECT_NEAR(f.jnd_error_stats.worst_x, 128, 60) << "worst error should sit beside the bar";
    // The bar itself is reproduced: its panel is open and its LEDs on.
    EXPECT_LT(std::abs(gsdfIndex({f.simulated.at(128, 32)}).value - gsdfIndex({2600}).value), 1.0);
}

TEST(Present, PqQuantizationErrorIsBelowOneJnd) {
    const auto p = builtin("hdr10-pq-1000");
    const DisplayFrame f = presentFrame(syntheticTestImage("smooth", 512, 256), p);
    // 10-bit PQ steps are designed to stay below the Barten threshold: under 1 JND here.
    EXPECT_PRED_FORMAT2(test::jndMaxBelow, f.jnd_error_stats, 1.0);
    for (auto c : f.panel_drive) ASSERT_LE(c, 1023);
}

TEST(Present, PqCodesMatchTheStandardsRounding) {
    const auto p = builtin("hdr10-pq-1000");
    Image img(4, 1, 1);
    img.data = {0.0f, 100.0f, 1000.0f, 5000.0f};
    const DisplayFrame f = presentFrame(img, p);
    // Full range, 10 bit: code = round(1023 · E'(L)); 100 cd/m² → E' = 0.5081 → 520; 1000 → 0.7518 → 769.
    EXPECT_EQ(f.panel_drive[1], 520);
    EXPECT_EQ(f.panel_drive[2], 769);
    EXPECT_EQ(f.panel_drive[3], 769) << "above the monitor's peak: clamped to it";
    EXPECT_EQ(f.census.above_peak, 1u);
}

TEST(Present, NonFiniteAndOutOfRangeInputsAreCountedNeverNaN) {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    Image img(6, 1, 1);
    img.data = {nan, inf, -inf, -5.0f, 0.0f, 1e30f};
    for (const char* name : {"hdr-projector-2700", "hdr-led-8500", "hdr10-pq-1000", "lcd-desktop-300", "lcd-medical-800"}) {
        const auto p = builtin(name);
        const DisplayFrame f = presentFrame(img, p);
        EXPECT_EQ(f.census.nonfinite, 3u) << name;
        EXPECT_TRUE(allFinite(f.simulated)) << name;
        EXPECT_TRUE(allFinite(f.jnd_error)) << name;
        EXPECT_NEAR(f.simulated.data[1], p.maxLuminance().cd_m2, 0.02 * p.maxLuminance().cd_m2) << name << ": +Inf shows peak";
        EXPECT_LT(f.simulated.data[0], 2 * p.minLuminance().cd_m2 + 0.1) << name << ": NaN shows black";
    }
}

TEST(Present, TinyAndExtremeShapes) {
    for (const char* name : {"hdr-projector-2700", "hdr-led-8500", "hdr10-pq-1000", "lcd-medical-800"}) {
        const auto p = builtin(name);
        for (auto [w, h] : {std::pair{1, 1}, std::pair{16384, 1}, std::pair{1, 300}}) {
            const Image img = syntheticTestImage("smooth", w, h);
            const DisplayFrame f = presentFrame(img, p);
            EXPECT_EQ(f.simulated.width, w);
            EXPECT_TRUE(allFinite(f.simulated)) << name << " " << w << "x" << h;
            EXPECT_PRED_FORMAT2(test::jndP99Below, f.jnd_error_stats, 3.0) << name << " " << w << "x" << h;
        }
    }
    EXPECT_THROW(presentFrame(Image(), builtin("hdr-led-8500")), InputError);
}

TEST(Present, BlackAndSaturatedImages) {
    for (const char* name : {"hdr-projector-2700", "hdr-led-8500"}) {
        const auto p = builtin(name);
        const DisplayFrame black = presentFrame(Image(64, 64, 1, 0.0f), p);
        EXPECT_PRED_FORMAT2(test::jndMaxBelow, black.jnd_error_stats, 0.5) << name << ": an all-black frame shows black";
        EXPECT_EQ(black.census.below_black, 64u * 64u);
        const DisplayFrame white = presentFrame(Image(64, 64, 1, 1e6f), p);
        EXPECT_PRED_FORMAT2(test::jndMaxBelow, white.jnd_error_stats, 0.5) << name << ": an all-saturated frame shows peak";
        for (auto d : white.backlight_drive) EXPECT_EQ(d, (1 << p.spec().backlight->drive_bits) - 1);
    }
}

TEST(Present, WritesOutputsAndReport) {
    const auto p = builtin("hdr-projector-2700");
    const DisplayFrame f = presentFrame(syntheticTestImage("default", 160, 90), p);
    const fs::path dir = tempDir("present");
    const std::string text = writeDisplayFrame(f, p, dir);
    const auto r = nlohmann::json::parse(text);
    for (const char* k : {"profile", "kind", "jnd_error", "clipped_pixels", "extrapolated_pixels", "seconds"}) EXPECT_TRUE(r.contains(k)) << k;
    for (const char* k : {"mean", "p99", "max"}) EXPECT_TRUE(r["jnd_error"].contains(k)) << k;
    for (const auto& file : r["files"]) EXPECT_TRUE(fs::exists(dir / file.get<std::string>())) << file;
    const ExrImage sim = readExr(dir / "simulated.exr");
    ASSERT_EQ(sim.luminance.width, 160);
    for (size_t i = 0; i < sim.luminance.pixels(); ++i) ASSERT_EQ(sim.luminance.data[i], f.simulated.data[i]);
    fs::remove_all(dir);
}

// Presenting and writing report through the one progress callback: fractions that only grow to 1,
// files counted, and a false from the listener cancels.
TEST(Present, ReportsProgressAndCancels) {
    const auto p = builtin("hdr-projector-2700");
    std::vector<double> fractions;
    PresentOptions o;
    o.progress = [&](double f, std::string_view stage) {
        EXPECT_EQ(stage, "present");
        fractions.push_back(f);
        return true;
    };
    const DisplayFrame f = presentFrame(syntheticTestImage("default", 160, 90), p, o);
    ASSERT_GE(fractions.size(), 3u);
    EXPECT_EQ(fractions.front(), 0.0);
    EXPECT_EQ(fractions.back(), 1.0);
    EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
    o.progress = [](double fr, std::string_view) { return fr < 0.5; };
    EXPECT_THROW(presentFrame(syntheticTestImage("default", 160, 90), p, o), Cancelled);

    const fs::path dir = tempDir("present_progress");
    std::vector<std::int64_t> done;
    writeDisplayFrame(f, p, dir, [&](const ProgressReport& r) {
        EXPECT_EQ(r.stage, "write");
        EXPECT_EQ(r.unit, "files");
        EXPECT_EQ(r.total, 4);  // backlight.png, panel.png, simulated.exr, jnd_error.exr
        done.push_back(r.done);
        return true;
    });
    EXPECT_EQ(done, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
    const fs::path dir2 = tempDir("present_cancel");
    EXPECT_THROW(writeDisplayFrame(f, p, dir2, [](const ProgressReport& r) { return r.done < 2; }), Cancelled);
    EXPECT_FALSE(fs::exists(dir2 / "report.json")) << "a cancelled set has no report";
    fs::remove_all(dir);
    fs::remove_all(dir2);
}

TEST(ImageIo, ExrRoundTripIsExactAndRgbGivesLuminance) {
    const fs::path dir = tempDir("exr");
    Image y(37, 11, 1);
    for (size_t i = 0; i < y.pixels(); ++i) y.data[i] = static_cast<float>(std::pow(10.0, -3.0 + 7.0 * i / y.pixels()));
    writeExr(dir / "y.exr", y);
    const ExrImage back = readExr(dir / "y.exr");
    ASSERT_TRUE(back.hadY);
    for (size_t i = 0; i < y.pixels(); ++i) ASSERT_EQ(back.luminance.data[i], y.data[i]);

    Image rgb(2, 1, 3);
    rgb.data = {100, 100, 100, 0, 50, 0};
    writeExr(dir / "rgb.exr", Image(2, 1, 1, 1.0f), &rgb);
    // A file with only RGB: write one by hand with the Y channel absent is not possible through
    // writeExr, so check the Y-channel file wins and carries the RGB along.
    const ExrImage both = readExr(dir / "rgb.exr");
    EXPECT_EQ(both.rgb.channels, 3);
    EXPECT_EQ(both.luminance.data[0], 1.0f);
    fs::remove_all(dir);
}

TEST(ImageIo, UnreadableFilesNameTheFile) {
    const fs::path dir = tempDir("bad");
    std::ofstream(dir / "not.exr") << "this is not an EXR file";
    try {
        readExr(dir / "not.exr");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not.exr"), std::string::npos) << e.what();
    }
    EXPECT_THROW(readExr(dir / "missing.exr"), InputError);
    fs::remove_all(dir);
}

TEST(ImageIo, FailedWriteLeavesTheOldFile) {
    const fs::path dir = tempDir("atomic");
    writeExr(dir / "keep.exr", Image(2, 2, 1, 5.0f));
    EXPECT_THROW(writeExr(dir / "keep.exr", Image(0, 0, 1)), Error);
    EXPECT_EQ(readExr(dir / "keep.exr").luminance.data[0], 5.0f);
    EXPECT_THROW(writeExr(dir / "no_such_dir" / "x.exr", Image(2, 2, 1)), Error);
    fs::remove_all(dir);
}

TEST(ToneMap, ExposureSeriesDoublesPerStop) {
    const auto sdr = builtin("lcd-desktop-300");
    Image img(3, 1, 1);
    img.data = {1.0f, 4.0f, 1000.0f};
    const DriveImage e0 = toneMapLogLinear(img, sdr, 0), e2 = toneMapLogLinear(img, sdr, 2);
    EXPECT_EQ(e0.ddl[2], 255) << "exposure 0 maps the brightest pixel to white";
    // +2 stops: the 1 cd/m² pixel is driven like the 4 cd/m² pixel at 0 stops (gamma 2.2, within 1 DDL).
    EXPECT_NEAR(e2.ddl[0], e0.ddl[1], 1);
    EXPECT_GT(e2.ddl[1], e0.ddl[1]);
}

TEST(ToneMap, JndRangeMapSpansTheDisplay) {
    const auto sdr = builtin("lcd-medical-800");
    const Image img = syntheticTestImage("smooth", 200, 50);
    const Image mapped = jndRangeMap(img, sdr);
    const auto [lo, hi] = finiteRange(mapped);
    EXPECT_NEAR(gsdfIndex({lo}).value, sdr.jndMin().value, 1e-3);
    EXPECT_NEAR(gsdfIndex({hi}).value, sdr.jndMax().value, 1e-3);
    const Image flat = jndRangeMap(Image(4, 4, 1, 7.0f), sdr);  // degenerate: a constant image
    EXPECT_TRUE(allFinite(flat));
}

TEST(JndError, StatisticsAndSizeMismatch) {
    Image a(100, 1, 1, 100.0f), b(100, 1, 1, 100.0f);
    const double step = gsdfLuminance({gsdfIndex({100}).value + 2.0}).cd_m2;
    b.data[42] = static_cast<float>(step);  // one pixel 2 JND off
    const JndErrorStats e = compareInJnd(b, a);
    EXPECT_NEAR(e.max, 2.0, 1e-4);
    EXPECT_EQ(e.worst_x, 42);
    EXPECT_NEAR(e.mean, 0.02, 1e-5);
    EXPECT_LE(e.p99, 1e-3);
    EXPECT_THROW(compareInJnd(Image(2, 2, 1), Image(3, 2, 1)), Error);
}
