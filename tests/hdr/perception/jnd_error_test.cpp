// compareInJnd and JndErrorHistogram: the one p99 (nearest-rank over the finite pixels, read at the
// histogram's resolution), the non-finite count beside it, masks, the worst pixel, independence from
// the thread count, and the failure message of the test helper every image comparison uses.
#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/perception/jnd_error.h"
#include "core/parallel.h"
#include "support/jnd_expect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace hdrvr;

namespace {

// An image whose pixel i is `errors[i]` JND above 100 cd/m² (the reference is a flat 100 cd/m²).
Image offsetBy(const std::vector<double>& errors, int width) {
    Image img(width, static_cast<int>(errors.size()) / width, 1);
    const double j0 = gsdfIndex({100}).value;
    for (size_t i = 0; i < errors.size(); ++i) img.data[i] = static_cast<float>(gsdfLuminance({j0 + errors[i]}).cd_m2);
    return img;
}

// The per-pixel errors compareInJnd scores (|j(got) − j(expected)| through jndTable, in double).
std::vector<double> errorsOf(const Image& got, const Image& expected) {
    std::vector<double> e(got.pixels());
    for (size_t i = 0; i < e.size(); ++i) e[i] = std::abs(jndTable().index(got.data[i]) - jndTable().index(expected.data[i]));
    return e;
}

// The exact nearest-rank p99.
double exactP99(std::vector<double> e) {
    std::sort(e.begin(), e.end());
    return e[JndErrorHistogram::p99Rank(e.size()) - 1];
}

}  // namespace

// The stated definition: never below the exact nearest-rank p99, at most one bin above it (1e-3 JND
// below 10 JND, 0.1 JND above), never above the max; on errors spread over both bin widths.
TEST(JndError, P99IsTheNearestRankAtTheHistogramsResolution) {
    std::mt19937 rng(7);
    for (double scale : {0.01, 1.0, 30.0}) {
        for (int n : {1, 2, 99, 100, 101, 1000, 4096}) {
            std::exponential_distribution<double> d(1.0 / scale);
            std::vector<double> e(static_cast<size_t>(n));
            for (double& v : e) v = d(rng);
            const Image got = offsetBy(e, n), expected(n, 1, 1, 100.0f);
            const JndErrorStats s = compareInJnd(got, expected);
            const std::vector<double> scored = errorsOf(got, expected);
            const double exact = exactP99(scored);
            const double bin = exact < 10 ? 1e-3 : 0.1;
            EXPECT_GE(s.p99, exact) << "scale " << scale << " n " << n;
            EXPECT_LE(s.p99, exact + bin) << "scale " << scale << " n " << n;
            EXPECT_LE(s.p99, s.max) << "scale " << scale << " n " << n;
            EXPECT_EQ(s.compared, size_t(n));
            // The histogram fed by a caller that scores errors itself (the dual-modulation
            // factorization's comparison of two backlights) gives the same p99.
            JndErrorHistogram h;
            for (double v : scored) h.add(v);
            EXPECT_EQ(h.p99(scored.size(), s.max), s.p99) << "scale " << scale << " n " << n;
        }
    }
}

TEST(JndError, P99RankIsCeilOf99Percent) {
    for (auto [n, rank] : {std::pair<size_t, size_t>{1, 1}, {99, 99}, {100, 99}, {101, 100}, {200, 198}, {1000, 990}})
        EXPECT_EQ(JndErrorHistogram::p99Rank(n), rank) << n;
    EXPECT_EQ(JndErrorHistogram().p99(0, 5.0), 0.0) << "no errors: 0";
}

// Above the last closed bin (2000 JND) the p99 is the max, not the bin's bottom.
TEST(JndError, P99AboveTheHistogramsRangeIsTheMax) {
    JndErrorHistogram h;
    for (int i = 0; i < 10; ++i) h.add(2500.0);
    EXPECT_EQ(h.p99(10, 2500.0), 2500.0);
}

// A NaN or Inf pixel is counted beside the figures, not scored; the figures cover the rest.
TEST(JndError, NonFinitePixelsAreCountedNotScored) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::vector<double> e(100, 0.0);
    e[10] = 2.0;
    Image got = offsetBy(e, 10);
    const Image expected(10, 10, 1, 100.0f);
    got.data[3] = nan;
    got.data[4] = inf;
    Image map;
    const JndErrorStats s = compareInJnd(got, expected, nullptr, &map);
    EXPECT_EQ(s.nonfinite, 2u);
    EXPECT_EQ(s.compared, 98u);
    EXPECT_NEAR(s.max, 2.0, 1e-4);
    EXPECT_EQ(s.worst_x, 0);
    EXPECT_EQ(s.worst_y, 1);
    EXPECT_NEAR(s.mean, 2.0 / 98, 1e-5);
    EXPECT_TRUE(std::isfinite(s.p99));
    EXPECT_EQ(map.data[3], 1e9f) << "the map marks a non-finite pixel as the largest error";
    // A non-finite reference pixel is counted alike.
    Image ref2 = expected;
    ref2.data[0] = -inf;
    EXPECT_EQ(compareInJnd(expected, ref2).nonfinite, 1u);
}

TEST(JndError, MaskSelectsThePixelsCompared) {
    std::vector<double> e(16, 0.5);
    e[5] = 4.0;
    const Image got = offsetBy(e, 4), expected(4, 4, 1, 100.0f);
    std::vector<std::uint8_t> mask(16, 1);
    mask[5] = 0;
    const JndErrorStats s = compareInJnd(got, expected, &mask);
    EXPECT_EQ(s.compared, 15u);
    EXPECT_NEAR(s.max, 0.5, 1e-4);
    const std::vector<std::uint8_t> none(16, 0);
    EXPECT_EQ(compareInJnd(got, expected, &none).compared, 0u);
    const std::vector<std::uint8_t> shortMask(15, 1);
    EXPECT_THROW(compareInJnd(got, expected, &shortMask), Error);
    EXPECT_THROW(compareInJnd(Image(2, 2, 1), Image(3, 2, 1)), Error);
}

// The worst pixel is the first in row order among equal errors, and every figure is the same for
// any thread count.
TEST(JndError, WorstPixelAndFiguresDoNotDependOnTheThreadCount) {
    std::vector<double> e(64 * 64);
    for (size_t i = 0; i < e.size(); ++i) e[i] = double((i * 37) % 101) / 50.0;
    const Image got = offsetBy(e, 64), expected(64, 64, 1, 100.0f);
    JndErrorStats one, many;
    {
        ScopedWorkerCount w(1);
        one = compareInJnd(got, expected);
    }
    {
        ScopedWorkerCount w(7);
        many = compareInJnd(got, expected);
    }
    EXPECT_EQ(one.mean, many.mean);
    EXPECT_EQ(one.p99, many.p99);
    EXPECT_EQ(one.max, many.max);
    EXPECT_EQ(one.worst_x, many.worst_x);
    EXPECT_EQ(one.worst_y, many.worst_y);
    const size_t first = size_t(std::find_if(e.begin(), e.end(), [](double v) { return v == 2.0; }) - e.begin());
    EXPECT_EQ(size_t(one.worst_y) * 64 + size_t(one.worst_x), first);
    EXPECT_EQ(one.worst_expected_cd_m2, 100.0);
    EXPECT_EQ(one.worst_got_cd_m2, double(got.data[first]));
}

// What a failing image comparison prints: the figure as a multiple of the tolerance and the worst
// pixel with both luminances; a NaN pixel or an empty comparison fails within tolerance.
TEST(JndExpect, FailurePrintsTheWorstPixelAndTheMultipleOfTheTolerance) {
    std::vector<double> e(100, 0.0);
    e[57] = 1.5;
    const Image got = offsetBy(e, 10), expected(10, 10, 1, 100.0f);
    const JndErrorStats s = compareInJnd(got, expected);
    EXPECT_TRUE(test::jndMaxBelow("s", "2.0", s, 2.0));
    const auto r = test::jndMaxBelow("s", "tol", s, 0.5);
    ASSERT_FALSE(r);
    const std::string m = r.message();
    std::ostringstream multiple;
    multiple << "max " << s.max << " JND is " << s.max / 0.5 << "x the tolerance tol = 0.5 JND";
    EXPECT_NEAR(s.max, 1.5, 1e-3);
    EXPECT_NE(m.find(multiple.str()), std::string::npos) << m;
    EXPECT_NE(m.find("worst pixel (7, 5): expected 100 cd/m²"), std::string::npos) << m;
    EXPECT_TRUE(test::jndP99AtMost("s", "1e-3", s, 1e-3)) << "one outlier in 100 is above the p99";
    Image bad = got;
    bad.data[0] = std::numeric_limits<float>::quiet_NaN();
    const auto rn = test::jndP99Below("s", "1", compareInJnd(bad, expected), 1.0);
    ASSERT_FALSE(rn) << "a NaN pixel fails whatever the figures";
    EXPECT_NE(std::string(rn.message()).find("NaN/Inf pixels: 1 (must be none)"), std::string::npos) << rn.message();
    const std::vector<std::uint8_t> none(100, 0);
    EXPECT_FALSE(test::jndMaxBelow("s", "1", compareInJnd(got, expected, &none), 1.0)) << "nothing compared";
}
