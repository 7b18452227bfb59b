// Codes onto screens with fewer bits: identity where the bits are there, nearest level, and the
// ordered dither whose 8 × 8 mean keeps the code; the JND error of both choices on a PQ ramp.
#include "core/error.h"
#include "hdr/perception/pq.h"
#include "hdr/display/screen_levels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hdrvr;

namespace {

std::vector<std::uint16_t> flat(int w, int h, int code) { return std::vector<std::uint16_t>(size_t(w) * h, std::uint16_t(code)); }

// A 10-bit ramp of every code, each code a kDitherPeriod-wide column, kDitherPeriod rows high.
std::vector<std::uint16_t> ramp10(int& w, int& h) {
    w = 1024 * kDitherPeriod;
    h = kDitherPeriod;
    std::vector<std::uint16_t> c(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) c[size_t(y) * w + x] = std::uint16_t(x / kDitherPeriod);
    return c;
}

double pqCdM2(double code) { return pqDecode(pqSignalFromCode(code, 10, false)).cd_m2; }

}  // namespace

TEST(ScreenLevels, EnoughBitsIsTheIdentityForEveryCode) {
    int w = 0, h = 0;
    const auto codes = ramp10(w, h);
    for (auto d : {ScreenDither::Nearest, ScreenDither::Ordered, ScreenDither::OrderedTemporal})
        EXPECT_EQ(toScreenLevels(codes, w, h, 10, 10, d, 3), codes) << toString(d);
}

TEST(ScreenLevels, EightBitCodesWidenAsTheServerDoes) {
    std::vector<std::uint16_t> codes(256);
    for (int v = 0; v < 256; ++v) codes[size_t(v)] = std::uint16_t(v);
    const auto l = toScreenLevels(codes, 256, 1, 8, 10, ScreenDither::Ordered);
    // The X server widens an 8-bit channel to 10 by repeating its top bits: v·4 + v/64.
    for (int v = 0; v < 256; ++v) EXPECT_EQ(l[size_t(v)], v * 4 + v / 64) << v;
}

TEST(ScreenLevels, NearestRoundsToTheNearestEightBitLevel) {
    for (int code : {0, 1, 2, 3, 511, 513, 1022, 1023}) {
        const auto l = toScreenLevels(flat(1, 1, code), 1, 1, 10, 8, ScreenDither::Nearest);
        EXPECT_EQ(l[0], std::lround(code * 255.0 / 1023.0)) << code;
    }
}

TEST(ScreenLevels, OrderedDitherKeepsEveryCodeInTheCellMean) {
    const int n = kDitherPeriod;
    for (auto d : {ScreenDither::Ordered, ScreenDither::OrderedTemporal})
        for (int frame : {0, 1, 5})
            for (int code = 0; code < 1024; ++code) {
                const auto l = toScreenLevels(flat(n, n, code), n, n, 10, 8, d, frame);
                const double v = code * 255.0 / 1023.0;
                double mean = 0;
                for (auto x : l) {
                    ASSERT_TRUE(x == std::floor(v) || x == std::ceil(v)) << code << " gave level " << x;
                    mean += x;
                }
                mean /= double(n * n);
                // floor(v + (k + ½)/64) over the 64 thresholds: the mean is v to within 1/128 of a step.
                ASSERT_NEAR(mean, v, 1.0 / 128.0 + 1e-12) << toString(d) << " code " << code;
            }
}

TEST(ScreenLevels, TemporalDitherMovesThePattern) {
    const int n = kDitherPeriod;
    const auto f0 = toScreenLevels(flat(n, n, 514), n, n, 10, 8, ScreenDither::OrderedTemporal, 0);
    const auto f1 = toScreenLevels(flat(n, n, 514), n, n, 10, 8, ScreenDither::OrderedTemporal, 1);
    EXPECT_NE(f0, f1);
    EXPECT_EQ(f0, toScreenLevels(flat(n, n, 514), n, n, 10, 8, ScreenDither::Ordered, 0));
}

TEST(ScreenLevels, DitherBeatsNearestInTheBoxMeanOnAPqRamp) {
    int w = 0, h = 0;
    const auto codes = ramp10(w, h);
    const auto nearest = toScreenLevels(codes, w, h, 10, 8, ScreenDither::Nearest);
    const auto ordered = toScreenLevels(codes, w, h, 10, 8, ScreenDither::Ordered);
    const auto en = screenLevelError(codes, nearest, w, h, 10, 8, pqCdM2);
    const auto eo = screenLevelError(codes, ordered, w, h, 10, 8, pqCdM2);
    std::printf("10-bit PQ ramp on 8 bits, JND error: nearest pixel mean %.3f max %.3f, box mean %.3f max %.3f; "
                "ordered pixel mean %.3f max %.3f, box mean %.3f max %.3f\n",
                en.pixel.mean, en.pixel.max, en.box.mean, en.box.max, eo.pixel.mean, eo.pixel.max, eo.box.mean, eo.box.max);
    // Nearest: a flat code errs the same on every pixel, so the box error equals the pixel error.
    EXPECT_NEAR(en.box.max, en.pixel.max, 0.05 * en.pixel.max);
    // Half an 8-bit PQ step is at least one JND somewhere on the ramp (steps reach ~4 JND near 100 cd/m²).
    EXPECT_GT(en.box.max, 1.0);
    // The dither's box mean is the code's light to within a small fraction of a JND.
    EXPECT_LT(eo.box.max, 0.25 * en.box.max);
    EXPECT_LT(eo.box.mean, 0.25 * en.box.mean);
    // Per pixel it errs by up to one whole 8-bit step: never less than nearest's half step.
    EXPECT_GE(eo.pixel.max, en.pixel.max);
}

TEST(ScreenLevels, BadInputIsRefusedNamingTheValue) {
    EXPECT_THROW(toScreenLevels(flat(2, 2, 1), 3, 2, 10, 8, ScreenDither::Ordered), InputError);
    EXPECT_THROW(toScreenLevels(flat(2, 2, 1), 2, 2, 0, 8, ScreenDither::Ordered), InputError);
    EXPECT_THROW(toScreenLevels(flat(2, 2, 1), 2, 2, 10, 17, ScreenDither::Ordered), InputError);
    try {
        parseScreenDither("floyd");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("'floyd'"), std::string::npos) << e.what();
    }
    EXPECT_EQ(parseScreenDither("ordered-temporal"), ScreenDither::OrderedTemporal);
}
