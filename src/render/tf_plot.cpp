#include "render/tf_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hdrvr {

std::string operandAxisTitle(Operand operand, const std::string& valueUnit) {
    switch (operand) {
        case Operand::Value: return "VALUE (" + valueUnit + ")";
        case Operand::Gradient: return "GRADIENT MAGNITUDE (" + valueUnit + "/MM)";
        case Operand::Product: return "VALUE X GRADIENT (" + valueUnit + "2/MM)";
    }
    return "OPERAND";
}

LinePlot plotTfOverHistogram(const Histogram& h, const TransferFunction& tf, double levelMax, const std::string& valueUnit,
                             int width, int height) {
    LinePlot plot(width, height);
    const double lo = h.lo, hi = h.hi > h.lo ? h.hi : h.lo + 1;
    const double top = levelMax > 0 && std::isfinite(levelMax) ? levelMax : 1;
    plot.setRange(lo, hi, 0, top * 1.05);
    plot.setAxisTitles(operandAxisTitle(tf.operand, valueUnit), "LEVEL (JND ABOVE BLACK)");
    double maxLog = 0;
    for (auto n : h.counts) maxLog = std::max(maxLog, std::log1p(double(n)));
    PlotBars bars{{}, {200, 200, 200}, "HISTOGRAM (LOG COUNT)"};
    const double w = h.binWidth();
    for (size_t i = 0; i < h.counts.size() && maxLog > 0; ++i)
        if (h.counts[i] > 0) bars.bars.push_back({lo + w * double(i), lo + w * double(i + 1), top * std::log1p(double(h.counts[i])) / maxLog});
    plot.add(std::move(bars));
    PlotSeries level{{}, {20, 60, 220}, true, false, false, "LEVEL TF"};
    constexpr int kSamples = 512;
    for (int i = 0; i <= kSamples; ++i) {
        const double x = lo + (hi - lo) * i / kSamples;
        level.points.emplace_back(x, std::clamp(tf.level(x), 0.0, top));
    }
    plot.add(std::move(level));
    return plot;
}

LinePlot plotErrorAgainstTime(std::vector<PlotSeries> series, double targetJnd, const std::string& timeTitle,
                              const std::string& errorTitle, int width, int height) {
    double xmin = std::numeric_limits<double>::infinity(), xmax = 0, ymin = xmin, ymax = 0;
    for (const auto& s : series)
        for (const auto& [x, y] : s.points) {
            if (!(x > 0) || !(y > 0) || !std::isfinite(x) || !std::isfinite(y)) continue;
            xmin = std::min(xmin, x), xmax = std::max(xmax, x);
            ymin = std::min(ymin, y), ymax = std::max(ymax, y);
        }
    if (targetJnd > 0) ymin = std::min(ymin, targetJnd), ymax = std::max(ymax, targetJnd);
    if (!std::isfinite(xmin)) xmin = 1e-3, xmax = 1;
    if (!std::isfinite(ymin)) ymin = 1e-3, ymax = 1;
    // Whole decades around the data, so every axis has at least two labelled ticks.
    const auto decadeBelow = [](double v) { return std::pow(10.0, std::floor(std::log10(v))); };
    const auto decadeAbove = [](double v) { return std::pow(10.0, std::ceil(std::log10(v) + 1e-9)); };
    LinePlot plot(width, height);
    plot.setRange(decadeBelow(xmin), std::max(decadeAbove(xmax), 10 * decadeBelow(xmin)), decadeBelow(ymin),
                  std::max(decadeAbove(ymax), 10 * decadeBelow(ymin)), true);
    plot.setLogX(true);
    plot.setAxisTitles(timeTitle, errorTitle);
    if (targetJnd > 0) {
        char text[48];
        std::snprintf(text, sizeof text, "TARGET %g JND", targetJnd);
        plot.addHorizontal(targetJnd, {220, 0, 0}, true, text);
    }
    for (auto& s : series) {
        s.markers = true;
        plot.add(std::move(s));
    }
    return plot;
}

}  // namespace hdrvr
