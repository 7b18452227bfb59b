// The report plot rasterizer and the conformance charts.
#include "hdr/conformance_plot.h"
#include "hdr/error.h"
#include "hdr/gsdf.h"
#include "hdr/plot.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace hdrvr;

namespace {
size_t countColour(const std::vector<std::uint8_t>& px, Rgb8 c) {
    size_t n = 0;
    for (size_t i = 0; i + 2 < px.size(); i += 3) n += px[i] == c.r && px[i + 1] == c.g && px[i + 2] == c.b;
    return n;
}
}  // namespace

TEST(Plot, NiceTicks) {
    EXPECT_EQ(niceTicks(0, 255), (std::vector<double>{0, 50, 100, 150, 200, 250}));
    EXPECT_EQ(niceTicks(-20, 20, 4), (std::vector<double>{-20, -10, 0, 10, 20}));
    EXPECT_TRUE(niceTicks(1, 1).empty());
    EXPECT_TRUE(niceTicks(0, std::nan("")).empty());
}

TEST(Plot, DrawsSeriesAxesAndReferenceLines) {
    LinePlot p(200, 120);
    p.setRange(0, 10, -5, 5);
    p.add({{{0, 0}, {10, 4}}, {10, 20, 200}, true, true, false});
    p.addHorizontal(3, {200, 0, 0});
    const auto px = p.render();
    ASSERT_EQ(px.size(), 200u * 120u * 3u);
    EXPECT_GT(countColour(px, {10, 20, 200}), 150u);  // a 2-px line across ~150 px, plus markers
    EXPECT_GT(countColour(px, {200, 0, 0}), 40u);     // dashed: about half of ~130 px
    EXPECT_GT(countColour(px, {0, 0, 0}), 200u);      // axes, ticks, labels
    EXPECT_THROW(p.setRange(1, 1, 0, 1), Error);
    EXPECT_THROW(p.setRange(0, 1, 0, 1, true), Error);
    EXPECT_THROW(LinePlot(10, 10), Error);
}

TEST(Plot, ConformanceChartsShowTheToleranceBand) {
    std::vector<CurvePoint> pts;
    for (int d = 0; d <= 255; d += 15) pts.push_back({double(d), 0.5 + 299.5 * std::pow(d / 255.0, 2.2)});
    const auto r = assessConformance(pts, 255, {0.1}, DisplayClass::Primary);
    const auto dev = conformanceDeviationPlot(r).render();
    EXPECT_GT(countColour(dev, {210, 40, 40}), 300u);  // ±10 % lines
    EXPECT_GT(countColour(dev, {30, 90, 200}), 300u);  // the measured deviation
    const auto resp = conformanceResponsePlot(r, &r).render();
    EXPECT_GT(countColour(resp, {20, 150, 60}), 300u);
}
