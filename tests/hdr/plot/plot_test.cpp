// The report plot rasterizer and the conformance charts.
#include "hdr/calibration/conformance_plot.h"
#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/plot/plot.h"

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
    p.add({{{0, 0}, {10, 4}}, {10, 20, 200}, true, true, false, ""});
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

TEST(Plot, AxisTitlesLegendBarsAndLogAxesAreDrawn) {
    const Rgb8 curve{10, 20, 200}, bar{150, 150, 150};
    LinePlot bare(300, 200), full(300, 200);
    for (LinePlot* p : {&bare, &full}) {
        p->setRange(1, 1000, 0.01, 10, true);
        p->setLogX(true);
        p->add({{{1, 0.01}, {1000, 10}}, curve, true, false, false, p == &full ? "CURVE" : ""});
    }
    full.setAxisTitles("TIME (S)", "ERROR (JND)");
    full.add(PlotBars{{{10, 100, 1}}, bar, "BARS"});
    const auto a = bare.render(), b = full.render();
    // On log-log axes the line from (1, 0.01) to (1000, 10) is straight: its pixels lie on the
    // diagonal between the plot's corners in both plots.
    EXPECT_GT(countColour(a, curve), 200u);
    EXPECT_GT(countColour(b, {0, 0, 0}), countColour(a, {0, 0, 0}) + 100u);  // titles and legend text
    EXPECT_GT(countColour(b, bar), 500u);                                     // the bar and its legend swatch
    EXPECT_THROW(LinePlot(100, 100).setLogX(true), Error);                    // default x range 0..1
}

TEST(Plot, DrawTextWritesGlyphsInsideTheBufferOnly) {
    std::vector<std::uint8_t> rgb(20 * 10 * 3, 0);
    drawBitmapText(rgb, 20, 10, 0, 0, "AP", {255, 255, 255});
    EXPECT_EQ(bitmapTextWidth("AP"), 11);
    EXPECT_EQ(bitmapTextWidth("R", 3), 15);
    const size_t lit = countColour(rgb, {255, 255, 255});
    EXPECT_GT(lit, 20u);
    // Off the buffer nothing is drawn (and nothing written out of bounds: ASan checks it); partly
    // inside, only the inside part.
    drawBitmapText(rgb, 20, 10, 100, 100, "L", {1, 2, 3});
    EXPECT_EQ(countColour(rgb, {1, 2, 3}), 0u);
    drawBitmapText(rgb, 20, 10, -3, -3, "L", {1, 2, 3}, 2);
    EXPECT_GT(countColour(rgb, {1, 2, 3}), 0u);
    EXPECT_LT(countColour(rgb, {1, 2, 3}), 4u * 11u);  // fewer than the whole L (11 font pixels, 2×2 each)
    EXPECT_EQ(rgb.size(), 20u * 10u * 3u);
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
