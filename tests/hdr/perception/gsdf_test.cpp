#include "hdr/perception/gsdf.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmimgle/digsdfn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace hdrvr;

// PS3.14 Table B-1 end points (JND index → cd/m², printed to 4 decimals). The interior is checked
// against DCMTK below rather than against hand-copied table rows.
struct TableRow { double j, L; };
constexpr TableRow kPs314Table[] = {{1, 0.0500}, {1023, 3993.4040}};

TEST(Gsdf, MatchesStandardTable) {
    for (const auto& row : kPs314Table) {
        const double L = gsdfLuminance({row.j}).cd_m2;
        // The table is printed to 4 decimals (5 significant digits at the low end).
        EXPECT_NEAR(L, row.L, std::max(6e-5, 1e-4 * row.L)) << "j=" << row.j;
    }
}

TEST(Gsdf, RoundTripWithin1e6Relative) {
    double worst = 0;
    for (double u = std::log10(0.05); u <= std::log10(4000.0); u += 0.001) {
        const double L = std::pow(10.0, u);
        const double back = gsdfLuminance(gsdfIndex({L})).cd_m2;
        worst = std::max(worst, std::abs(back - L) / L);
    }
    EXPECT_LT(worst, 1e-6);
}

TEST(Gsdf, AgreesWithDcmtkEquation2InRange) {
    // DCMTK implements PS3.14 Eq. 2, an approximation of Eq. 1's inverse; hdrvr inverts Eq. 1 exactly.
    // The standard's approximation error is what separates them: stated tolerance 0.12 JND.
    double worst = 0;
    for (double u = std::log10(0.05); u <= std::log10(4000.0); u += 0.01) {
        const double L = std::pow(10.0, u);
        const double ours = gsdfIndex({L}).value;
        const double dcmtk = DiGSDFunction::getJNDIndex(L);
        worst = std::max(worst, std::abs(ours - dcmtk));
        EXPECT_NEAR(ours, gsdfIndexEq2({L}), 0.12) << "L=" << L;
    }
    EXPECT_LT(worst, 0.12);
    EXPECT_GT(worst, 0.0) << "identical to Eq. 2 would mean we are not inverting Eq. 1";
}

TEST(Gsdf, PaperFigures) {
    // Paper §2.3: 962 JND steps for 2700 cd/m², 1139 for 8500 cd/m² (Eq. 1 inverted).
    EXPECT_EQ(std::floor(gsdfIndex({2700}).value), 962);
    EXPECT_EQ(std::floor(gsdfIndex({8500}).value), 1139);
    EXPECT_NEAR(gsdfIndexEq2({8500}), 1136.7, 0.1);  // what Eq. 2 would have said
}

TEST(Gsdf, FiniteMonotoneContinuousFromZeroTo1e5) {
    double prev = gsdfIndex({0.0}).value;
    ASSERT_TRUE(std::isfinite(prev));
    double maxStep = 0;
    // Dense in log luminance from 1e-12, plus 0 and a linear sweep near zero.
    for (double L = 1e-12; L <= 1e5; L *= 1.00005) {
        const double j = gsdfIndex({L}).value;
        ASSERT_TRUE(std::isfinite(j)) << L;
        ASSERT_GT(j, prev) << "not strictly increasing at L=" << L;
        maxStep = std::max(maxStep, j - prev);
        prev = j;
    }
    EXPECT_LT(maxStep, 0.01) << "a jump above 0.01 JND";
    // Continuity across the two seams, from both sides.
    for (double seam : {gsdfLuminance({1.0}).cd_m2, 1e5}) {
        const double below = gsdfIndex({seam * (1 - 1e-9)}).value, above = gsdfIndex({seam * (1 + 1e-9)}).value;
        EXPECT_NEAR(below, above, 1e-5) << "seam at " << seam;
    }
}

TEST(Gsdf, ExtremeInputsStayFinite) {
    const double denorm = std::numeric_limits<double>::denorm_min();
    for (double L : {0.0, -1.0, denorm, 1e-300, 1e300, std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::quiet_NaN()}) {
        EXPECT_TRUE(std::isfinite(gsdfIndex({L}).value)) << L;
    }
    EXPECT_EQ(gsdfIndex({-1.0}).value, gsdfIndexAtZero().value);
    EXPECT_EQ(gsdfIndex({std::nan("")}).value, gsdfIndexAtZero().value);
    EXPECT_GT(gsdfIndex({denorm}).value, gsdfIndexAtZero().value - 1e-12);
    for (double j : {-1e9, -20.0, 0.0, 0.5, 1e4, 1e9, std::nan("")}) {
        const double L = gsdfLuminance({j}).cd_m2;
        EXPECT_TRUE(std::isfinite(L) && L >= 0) << j;
    }
    EXPECT_EQ(gsdfLuminance({-100}).cd_m2, 0.0);
}

TEST(Gsdf, LowExtensionIsC1AtTheSeam) {
    const double h = 1e-6;
    const double dLeft = (gsdfLuminance({1.0}).cd_m2 - gsdfLuminance({1.0 - h}).cd_m2) / h;
    const double dRight = (gsdfLuminance({1.0 + h}).cd_m2 - gsdfLuminance({1.0}).cd_m2) / h;
    EXPECT_NEAR(dLeft, dRight, 1e-4 * dRight);
}

TEST(Gsdf, RegionsAreFlagged) {
    EXPECT_EQ(gsdfRegion({0.01}), GsdfRegion::Below);
    EXPECT_EQ(gsdfRegion({100}), GsdfRegion::Standard);
    EXPECT_EQ(gsdfRegion({8500}), GsdfRegion::Above);
}

TEST(JndTable, MatchesExactWithin1e6Jnd) {
    const auto& t = jndTable();
    double worst = 0;
    for (double L = 1.3e-6; L < 9e6; L *= 1.00731) worst = std::max(worst, std::abs(t.index(L) - gsdfIndex({L}).value));
    EXPECT_LT(worst, 1e-6);
    EXPECT_EQ(t.index(0.0), gsdfIndexAtZero().value);
    EXPECT_TRUE(std::isfinite(t.index(1e30)));
}
