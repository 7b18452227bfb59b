#include "core/quantize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace hdrvr;

TEST(ThresholdIndex, EqualsUpperBoundEverywhere) {
    std::vector<double> levels;
    for (int d = 0; d < 1024; ++d) levels.push_back(1e-3 + std::pow(d / 1023.0, 2.2));
    const auto thr = geometricMidpoints(levels);
    const ThresholdIndex index(thr);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-6, 1);
    for (int i = 0; i < 200000; ++i) {
        const float x = static_cast<float>(std::pow(10.0, u(rng)));
        ASSERT_EQ(index(x), static_cast<std::uint32_t>(std::upper_bound(thr.begin(), thr.end(), x) - thr.begin())) << x;
    }
    for (float x : thr) ASSERT_EQ(index(x), static_cast<std::uint32_t>(std::upper_bound(thr.begin(), thr.end(), x) - thr.begin()));
    EXPECT_EQ(index(0.0f), 0u);
    EXPECT_EQ(index(-1.0f), 0u);
    EXPECT_EQ(index(std::nanf("")), 0u);
    EXPECT_EQ(index(1e30f), thr.size());
}
