// The dual-modulation backlight model and the two factorizations (jnd-optimal, seetzen).
#include "hdr/display/dual_modulation.h"
#include "core/error.h"
#include "core/parallel.h"
#include "hdr/display/present.h"
#include "hdr/io/profile_json.h"
#include "hdr/display/test_images.h"
#include "support/jnd_expect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace hdrvr;
namespace fs = std::filesystem;

namespace {
DisplayProfile builtin(const std::string& name) {
    return ProfileLibrary({fs::path(HDRVR_SOURCE_RESOURCES) / "displays"}).load(name);
}

// A CT-like frame: dark background, a bright ring and a small bright disc (where the LED halo is).
Image ringFrame(int w, int h, float peak) {
    Image img(w, h, 1, 0.06f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = (x - 0.5 * w) / h, dy = (y - 0.5 * h) / h, r = std::hypot(dx, dy);
            if (r > 0.30 && r < 0.36) img.at(x, y) = peak;
            else if (r < 0.30) img.at(x, y) = 2.0f + 40.0f * float(0.5 + 0.5 * std::cos(30 * dx));
            if (std::hypot(dx - 0.38, dy + 0.3) < 0.03) img.at(x, y) = 0.8f * peak;
        }
    return img;
}

struct TestFrame {
    std::string name;
    Image image;
};

std::vector<TestFrame> testFrames(const DisplayProfile& p) {
    const float peak = static_cast<float>(p.maxLuminance().cd_m2);
    Image bar(256, 64, 1, 0.06f);
    for (int y = 0; y < 64; ++y)
        for (int x = 120; x < 136; ++x) bar.at(x, y) = 2600.0f;
    return {{"default", syntheticTestImage("default", 480, 270)},
            {"smooth", syntheticTestImage("smooth", 480, 270)},
            {"edges", syntheticTestImage("edges", 480, 270)},
            {"ring", ringFrame(480, 270, peak)},
            {"bar", bar}};
}

DisplayFrame present(const Image& img, const DisplayProfile& p, FactorizationMethod m) {
    PresentOptions o;
    o.factorization = m;
    return presentFrame(img, p, o);
}
}  // namespace

// The field computed element by element (separable in elements) equals the PSF summed cell by cell:
// on the LED grid (8 cells per element) and on the projector's raster (one, where the x pass runs
// over contiguous cells).
TEST(BacklightModel, FieldMatchesDirectSumOfThePsf) {
    for (const char* name : {"hdr-led-8500", "hdr-projector-2700"}) {
        const auto p = builtin(name);
        const BacklightModel m(p, 480, 270);
        ASSERT_EQ(m.gridWidth() % m.cols(), 0);
        const int over = m.gridWidth() / m.cols(), gw = m.gridWidth(), gh = m.gridHeight();
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(0, 1);
        std::vector<float> d(size_t(m.cols()) * m.rows());
        for (float& v : d) v = u(rng);
        std::vector<float> field;
        m.field(d, field);
        // Reference: Gaussian of the profile's σ (in element spacings) over every cell, truncated at 3σ
        // as the model's kernel is, normalised by the same sum over an all-on backlight.
        const double sigma = p.spec().backlight->psf_sigma * over;
        const int radius = int(std::ceil(3 * sigma));
        const auto k = [&](int i) { return std::abs(i) > radius ? 0.0 : std::exp(-0.5 * i * i / (sigma * sigma)); };
        double worst = 0;
        for (int gy = 0; gy < gh; gy += 7)
            for (int gx = 0; gx < gw; gx += 5) {
                double s = 0, n = 0;
                for (int cy = std::max(0, gy - radius); cy <= std::min(gh - 1, gy + radius); ++cy)
                    for (int cx = std::max(0, gx - radius); cx <= std::min(gw - 1, gx + radius); ++cx) {
                        const double w = k(cx - gx) * k(cy - gy);
                        s += w * d[size_t(cy / over) * m.cols() + cx / over];
                        n += w;
                    }
                const double leak = m.leak();
                worst = std::max(worst, std::abs(field[size_t(gy) * gw + gx] - (leak + (1 - leak) * std::min(1.0, s / n))));
            }
        EXPECT_LT(worst, 1e-5) << name << ": field differs from the direct PSF sum (tolerance 1e-5 of peak)";
    }
}

// fieldAdjoint is the transpose of the field's linear part: <a, field(d) − leak> = <adjoint(a), d>.
TEST(BacklightModel, FieldAdjointIsTheTranspose) {
    for (const char* name : {"hdr-led-8500", "hdr-projector-2700"}) {
        const auto p = builtin(name);
        const BacklightModel m(p, 320, 180);
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> u(0, 0.4f);  // low drives: the field does not saturate
        std::vector<float> d(size_t(m.cols()) * m.rows()), field, back;
        for (float& v : d) v = u(rng);
        m.field(d, field);
        std::vector<float> a(field.size());
        for (float& v : a) v = u(rng) - 0.2f;
        m.fieldAdjoint(a, field, back);
        double lhs = 0, rhs = 0;
        for (size_t i = 0; i < a.size(); ++i) lhs += double(a[i]) * (field[i] - m.leak());
        for (size_t e = 0; e < d.size(); ++e) rhs += double(back[e]) * d[e];
        EXPECT_NEAR(lhs, rhs, 1e-4 * std::abs(lhs)) << name;
    }
}

// On every test frame, jnd-optimal shows no larger JND error than Seetzen's, at p99 and in the mean
// (tolerance 0.01 JND: the p99 histogram's resolution above 10 JND is 0.1, so a tie counts as tie).
// The two-input adjoint (the descent's gradient and curvature in one pass) gives exactly what two
// calls give.
TEST(BacklightModel, PairedAdjointEqualsTwoAdjoints) {
    for (const char* name : {"hdr-led-8500", "hdr-projector-2700"}) {
        const auto p = builtin(name);
        const BacklightModel m(p, 320, 180);
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> u(0, 1);
        std::vector<float> d(size_t(m.cols()) * m.rows()), field;
        for (float& v : d) v = u(rng);
        m.field(d, field);
        std::vector<float> a(field.size()), b(field.size());
        for (size_t i = 0; i < a.size(); ++i) {
            a[i] = i % 3 ? u(rng) - 0.5f : 0.0f;  // zeros too: cells the loss never touched
            b[i] = i % 5 ? u(rng) : 0.0f;
        }
        std::vector<float> ga, gb, pa, pb;
        m.fieldAdjoint(a, field, ga);
        m.fieldAdjoint(b, field, gb);
        m.fieldAdjoint(a, b, field, pa, pb);
        EXPECT_EQ(pa, ga) << name;
        EXPECT_EQ(pb, gb) << name;
    }
}

TEST(Factorization, JndOptimalNeverWorseThanSeetzen) {
    for (const char* name : {"hdr-led-8500", "hdr-projector-2700"}) {
        const auto p = builtin(name);
        for (const auto& f : testFrames(p)) {
            const DisplayFrame opt = present(f.image, p, FactorizationMethod::JndOptimal);
            const DisplayFrame ref = present(f.image, p, FactorizationMethod::Seetzen);
            EXPECT_EQ(opt.factorization, FactorizationMethod::JndOptimal);
            EXPECT_EQ(ref.factorization, FactorizationMethod::Seetzen);
            const double tol = 0.01;
            EXPECT_LE(opt.jnd_error_stats.p99, ref.jnd_error_stats.p99 + tol)
                << name << " " << f.name << ": p99 " << opt.jnd_error_stats.p99 << " vs seetzen " << ref.jnd_error_stats.p99;
            EXPECT_LE(opt.jnd_error_stats.mean, ref.jnd_error_stats.mean + tol)
                << name << " " << f.name << ": mean " << opt.jnd_error_stats.mean << " vs seetzen " << ref.jnd_error_stats.mean;
        }
    }
}

// Where halos dominate (a bright ring on black on the LED display), choosing the backlight for the
// eye pays: p99 at most 3/4 of Seetzen's.
TEST(Factorization, JndOptimalReducesTheHaloError) {
    const auto p = builtin("hdr-led-8500");
    const Image img = ringFrame(480, 270, 8500.0f);
    const DisplayFrame opt = present(img, p, FactorizationMethod::JndOptimal);
    const DisplayFrame ref = present(img, p, FactorizationMethod::Seetzen);
    EXPECT_GT(ref.jnd_error_stats.p99, 10.0) << "the frame must have a halo for this test to mean anything";
    EXPECT_LT(opt.jnd_error_stats.p99, 0.75 * ref.jnd_error_stats.p99)
        << "p99 " << opt.jnd_error_stats.p99 << " vs seetzen " << ref.jnd_error_stats.p99;
}

// Drive values stay within what the hardware takes: backlight 0 … 2^bits − 1, panel 0 … max DDL.
TEST(Factorization, DriveLimitsRespected) {
    for (const char* name : {"hdr-led-8500", "hdr-projector-2700"}) {
        const auto p = builtin(name);
        const int maxB = (1 << p.spec().backlight->drive_bits) - 1, maxP = p.panelMaxDdl();
        for (const auto& f : testFrames(p)) {
            const DisplayFrame d = present(f.image, p, FactorizationMethod::JndOptimal);
            ASSERT_EQ(d.backlight_drive.size(), size_t(d.backlight_cols) * d.backlight_rows);
            ASSERT_EQ(d.panel_drive.size(), f.image.pixels());
            EXPECT_LE(*std::max_element(d.backlight_drive.begin(), d.backlight_drive.end()), maxB) << name << " " << f.name;
            EXPECT_LE(*std::max_element(d.panel_drive.begin(), d.panel_drive.end()), maxP) << name << " " << f.name;
            for (float v : d.simulated.data) ASSERT_TRUE(std::isfinite(v) && v >= 0) << name << " " << f.name;
        }
    }
}

// The same frame gives the same bits, run twice and with 1, 2 or 5 worker threads.
TEST(Factorization, DeterministicForAnyThreadCount) {
    for (const char* name : {"hdr-led-8500", "hdr-projector-2700"}) {
        const auto p = builtin(name);
        const Image img = ringFrame(400, 300, static_cast<float>(p.maxLuminance().cd_m2));
        const BacklightModel model(p, img.width, img.height);
        const DisplayFrame first = present(img, p, FactorizationMethod::JndOptimal);
        for (unsigned threads : {1u, 2u, 5u}) {
            const ScopedWorkerCount pin(threads);
            const DisplayFrame again = present(img, p, FactorizationMethod::JndOptimal);
            EXPECT_EQ(again.backlight_drive, first.backlight_drive) << name << ", " << threads << " threads";
            EXPECT_EQ(again.panel_drive, first.panel_drive) << name << ", " << threads << " threads";
        }
    }
}

TEST(Factorization, NamesParseAndBadNamesAreRefused) {
    EXPECT_EQ(parseFactorizationMethod("jnd-optimal"), FactorizationMethod::JndOptimal);
    EXPECT_EQ(parseFactorizationMethod("seetzen"), FactorizationMethod::Seetzen);
    EXPECT_STREQ(toString(FactorizationMethod::Seetzen), "seetzen");
    try {
        parseFactorizationMethod("optimal");
        FAIL() << "accepted 'optimal'";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("'optimal'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("seetzen"), std::string::npos) << e.what();
    }
}

// A frame shown visibly wrong is flagged, naming the cause; one shown right is not.
TEST(Present, WarnsWhenTheErrorOrClippingIsHigh) {
    const auto p = builtin("hdr-led-8500");
    const DisplayFrame bad = present(ringFrame(480, 270, 8500.0f), p, FactorizationMethod::Seetzen);
    ASSERT_EQ(bad.warnings.size(), 1u);
    EXPECT_NE(bad.warnings[0].find("halo"), std::string::npos) << bad.warnings[0];
    EXPECT_NE(bad.warnings[0].find("1000:1"), std::string::npos) << "names the panel contrast: " << bad.warnings[0];
    const DisplayFrame good = present(syntheticTestImage("smooth", 480, 270), builtin("hdr-projector-2700"), FactorizationMethod::JndOptimal);
    EXPECT_PRED_FORMAT2(test::jndP99Below, good.jnd_error_stats, kWarnP99Jnd);
    EXPECT_TRUE(good.warnings.empty()) << good.warnings[0];
    Image above(64, 64, 1, 1e5f);
    const DisplayFrame clipped = present(above, p, FactorizationMethod::JndOptimal);
    ASSERT_EQ(clipped.warnings.size(), 1u);
    EXPECT_NE(clipped.warnings[0].find("above peak"), std::string::npos) << clipped.warnings[0];
}
