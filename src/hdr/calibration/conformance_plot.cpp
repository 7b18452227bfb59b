#include "hdr/calibration/conformance_plot.h"

#include "hdr/perception/gsdf.h"
#include "hdr/perception/pq.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {
namespace {
constexpr Rgb8 kTarget{0, 0, 0}, kMeasured{30, 90, 200}, kPredicted{20, 150, 60}, kTolerance{210, 40, 40},
    kZero{120, 120, 120};

double maxLevelOf(const ConformanceReport& r) { return r.steps.empty() ? 1.0 : r.steps.back().levelHigh; }

std::vector<std::pair<double, double>> levelsOf(const ConformanceReport& r, double scale) {
    std::vector<std::pair<double, double>> out;
    if (r.steps.empty()) return out;
    out.emplace_back(r.steps.front().levelLow * scale, r.steps.front().low.cd_m2);
    for (const auto& s : r.steps) out.emplace_back(s.levelHigh * scale, s.high.cd_m2);
    return out;
}

std::vector<std::pair<double, double>> deviationsOf(const ConformanceReport& r) {
    std::vector<std::pair<double, double>> out;
    for (const auto& s : r.steps) out.emplace_back(0.5 * (s.jndLow + s.jndHigh), s.deviationPercent);
    return out;
}
}  // namespace

LinePlot conformanceResponsePlot(const ConformanceReport& m, const ConformanceReport* p, int width, int height) {
    LinePlot plot(width, height);
    const double maxLevel = maxLevelOf(m);
    double lo = m.minAtEye.cd_m2, hi = m.maxAtEye.cd_m2;
    if (p) lo = std::min(lo, p->minAtEye.cd_m2), hi = std::max(hi, p->maxAtEye.cd_m2);
    lo = std::max(lo, 1e-4);
    plot.setRange(0, maxLevel, std::pow(10.0, std::floor(std::log10(lo))), std::pow(10.0, std::ceil(std::log10(hi * 1.0001))),
                  true);
    plot.setAxisTitles("INPUT LEVEL (DDL)", "L' (CD/M2)");
    PlotSeries target{{}, kTarget, true, false, true, "GSDF TARGET"};
    for (int i = 0; i <= 256; ++i) {
        const double f = i / 256.0;
        target.points.emplace_back(f * maxLevel, gsdfLuminance({m.jndMin + f * (m.jndMax - m.jndMin)}).cd_m2);
    }
    plot.add(target);
    plot.add({levelsOf(m, 1.0), kMeasured, true, true, false, "MEASURED"});
    // The predicted response runs over the calibrated input's range; draw it on the same 0..1 span.
    if (p) plot.add({levelsOf(*p, maxLevel / maxLevelOf(*p)), kPredicted, true, true, false, "CALIBRATED (PREDICTED)"});
    return plot;
}

LinePlot conformanceDeviationPlot(const ConformanceReport& m, const ConformanceReport* p, int width, int height) {
    LinePlot plot(width, height);
    double span = 2.0 * m.tolerancePercent;
    span = std::max(span, 1.1 * m.maxDeviationPercent);
    if (p) span = std::max(span, 1.1 * p->maxDeviationPercent);
    const double j0 = m.steps.empty() ? 0 : m.steps.front().jndLow, j1 = m.steps.empty() ? 1 : m.steps.back().jndHigh;
    plot.setRange(j0, std::max(j1, j0 + 1), -span, span);
    plot.setAxisTitles("JND INDEX (STEP MIDPOINT)", "CONTRAST RESPONSE DEVIATION (%)");
    plot.addHorizontal(0, kZero, false);
    plot.addHorizontal(m.tolerancePercent, kTolerance, true,
                       std::string("TOLERANCE +/-") + (m.tolerancePercent == 10 ? "10" : "20") + "%");
    plot.addHorizontal(-m.tolerancePercent, kTolerance);
    plot.add({deviationsOf(m), kMeasured, true, true, false, "MEASURED"});
    if (p) plot.add({deviationsOf(*p), kPredicted, true, true, false, "CALIBRATED (PREDICTED)"});
    return plot;
}

LinePlot pqTrackingPlot(const PqTrackingReport& m, const PqTrackingReport* c, int width, int height) {
    LinePlot plot(width, height);
    const double maxCode = double((1 << m.bits) - 1);
    const double lo = std::max(1e-4, std::min(m.black.cd_m2, 0.01)), hi = std::max(m.peak.cd_m2, 1.0);
    plot.setRange(0, maxCode, std::pow(10.0, std::floor(std::log10(lo))), std::pow(10.0, std::ceil(std::log10(hi * 1.0001))),
                  true);
    plot.setAxisTitles("PQ CODE", "L (CD/M2)");
    PlotSeries target{{}, kTarget, true, false, true, "ST 2084 TARGET"};
    for (int i = 0; i <= 512; ++i) {
        const double code = maxCode * i / 512.0;
        target.points.emplace_back(code, pqDecode(pqSignalFromCode(code, m.bits, m.narrowRange)).cd_m2);
    }
    plot.add(target);
    const auto series = [](const PqTrackingReport& r) {
        std::vector<std::pair<double, double>> out;
        for (const auto& p : r.points) out.emplace_back(p.code, p.measured.cd_m2);
        return out;
    };
    plot.add({series(m), kMeasured, true, true, false, "MEASURED"});
    if (c) plot.add({series(*c), kPredicted, true, true, false, "CORRECTED (PREDICTED)"});
    return plot;
}

}  // namespace hdrvr
