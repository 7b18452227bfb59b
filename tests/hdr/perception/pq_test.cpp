// ST 2084 PQ: published reference points, edge rows, and the round trip.
#include "hdr/perception/pq.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace hdrvr {
namespace {

TEST(Pq, ConstantsAsTheStandardDerivesThem) {
    EXPECT_DOUBLE_EQ(kPqM1, 0.1593017578125);
    EXPECT_DOUBLE_EQ(kPqM2, 78.84375);
    EXPECT_DOUBLE_EQ(kPqC1, 0.8359375);
    EXPECT_DOUBLE_EQ(kPqC2, 18.8515625);
    EXPECT_DOUBLE_EQ(kPqC3, 18.6875);
    EXPECT_DOUBLE_EQ(kPqC1, kPqC3 - kPqC2 + 1.0);  // ST 2084 §5: c1 = c3 − c2 + 1
}

// Reference signal values (ITU-R BT.2100 / BT.2408: 100 cd/m² ≈ 50.8 %, 203 cd/m² ≈ 58 %,
// 1000 cd/m² ≈ 75.2 %; 10000 cd/m² is 100 %). Tolerance 5e-5 in signal (≈ 0.05 of a 10-bit code).
TEST(Pq, ReferencePoints) {
    struct Row {
        double cd_m2, signal;
    };
    const Row rows[] = {{0.0, 0.0}, {100.0, 0.50808}, {203.0, 0.58069}, {1000.0, 0.75183}, {10000.0, 1.0}};
    for (const auto& r : rows) {
        EXPECT_NEAR(pqEncode({r.cd_m2}), r.signal, 5e-5) << r.cd_m2 << " cd/m²";
        EXPECT_NEAR(pqDecode(r.signal).cd_m2, r.cd_m2, r.cd_m2 * 3e-4 + 1e-9) << r.signal;
    }
    // 10-bit full-range codes of HDR10 practice: 100 cd/m² → 520, 1000 cd/m² → 769.
    EXPECT_EQ(pqCodeFromSignal(pqEncode({100.0}), 10, false), 520.0);
    EXPECT_EQ(pqCodeFromSignal(pqEncode({1000.0}), 10, false), 769.0);
    // Narrow range (BT.2100 Table 9): 64 is 0, 940 is 1.
    EXPECT_EQ(pqCodeFromSignal(0.0, 10, true), 64.0);
    EXPECT_EQ(pqCodeFromSignal(1.0, 10, true), 940.0);
    EXPECT_DOUBLE_EQ(pqSignalFromCode(940.0, 10, true), 1.0);
    EXPECT_DOUBLE_EQ(pqSignalFromCode(32.0, 10, true), 0.0);  // below 64 clamps to black
    EXPECT_DOUBLE_EQ(pqSignalFromCode(4095.0, 12, false), 1.0);
}

TEST(Pq, EdgeRows) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(pqEncode({-5.0}), 0.0);
    EXPECT_EQ(pqEncode({nan}), 0.0);
    EXPECT_EQ(pqEncode({inf}), 1.0);
    EXPECT_EQ(pqEncode({20000.0}), 1.0);
    EXPECT_EQ(pqDecode(-0.1).cd_m2, 0.0);
    EXPECT_EQ(pqDecode(nan).cd_m2, 0.0);
    EXPECT_DOUBLE_EQ(pqDecode(1.5).cd_m2, 10000.0);
    EXPECT_DOUBLE_EQ(pqDecode(1.0).cd_m2, 10000.0);
    // The EOTF's black: E' below c1^(1/m2)-ish gives exactly 0.
    EXPECT_EQ(pqDecode(0.0).cd_m2, 0.0);
    EXPECT_GT(pqDecode(1e-4).cd_m2, 0.0);
}

TEST(Pq, RoundTripAndMonotone) {
    double prev = -1;
    for (int i = 0; i <= 4000; ++i) {
        const double L = 1e-4 * std::pow(10.0, i * 8.0 / 4000.0);  // 1e-4 .. 1e4 cd/m²
        const double e = pqEncode({L});
        EXPECT_GT(e, prev);
        prev = e;
        EXPECT_NEAR(pqDecode(e).cd_m2 / L, 1.0, 1e-9) << L;
    }
}

}  // namespace
}  // namespace hdrvr
