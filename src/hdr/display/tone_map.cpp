#include "hdr/display/tone_map.h"

#include "core/error.h"
#include "core/format_number.h"
#include "hdr/perception/gsdf.h"
#include "core/parallel.h"
#include "core/quantize.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {
namespace {

// Luminance at the eye per DDL, increasing; the display's forward model as a table.
std::vector<double> sdrTable(const DisplayProfile& p) {
    std::vector<double> L(p.panelMaxDdl() + 1);
    const double span = p.peak().cd_m2 - p.black().cd_m2;
    for (size_t d = 0; d < L.size(); ++d) L[d] = p.minLuminance().cd_m2 + span * p.panelOutput(double(d));
    return L;
}

}  // namespace

std::pair<double, double> finiteRange(const Image& img) {
    double lo = INFINITY, hi = -INFINITY;
    for (float v : img.data)
        if (std::isfinite(v)) {
            lo = std::min(lo, double(v));
            hi = std::max(hi, double(v));
        }
    if (!(lo <= hi)) return {0.0, 0.0};
    return {std::max(lo, 0.0), std::max(hi, 0.0)};
}

DriveImage toneMapLogLinear(const Image& lum, const DisplayProfile& display, double stops) {
    // 2^±64 spans far more than any luminance range; beyond it (or NaN) every pixel would clip.
    if (!(std::abs(stops) <= 64))
        throw InputError("exposure " + formatNumber(stops) + " f-stops; expected a finite value in -64 … 64");
    DriveImage out{lum.width, lum.height, display.spec().panel.bits, std::vector<std::uint16_t>(lum.pixels())};
    const double white = finiteRange(lum).second;
    // Relative output for the display: L · 2^stops / white, clipped to [0, 1]; drive through the
    // display's inverse response (its gamma, or its GSDF calibration) via a table of 4096 steps.
    constexpr int kSteps = 4096;
    std::vector<std::uint16_t> lut(kSteps + 1);
    for (int i = 0; i <= kSteps; ++i)
        lut[i] = static_cast<std::uint16_t>(std::lround(display.panelDrive(double(i) / kSteps)));
    const double scale = white > 0 ? std::exp2(stops) / white : 0.0;
    parallelFor(0, static_cast<std::ptrdiff_t>(lum.pixels()), [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i) {
            const float v = lum.data[i];
            const double rel = std::isfinite(v) ? std::clamp(v * scale, 0.0, 1.0) : (v > 0 ? 1.0 : 0.0);
            out.ddl[i] = lut[static_cast<size_t>(std::lround(rel * kSteps))];
        }
    }, 4096);
    return out;
}

Image jndRangeMap(const Image& lum, const DisplayProfile& display) {
    const auto [lo, hi] = finiteRange(lum);
    const auto& t = jndTable();
    const double j0 = t.index(lo), j1 = t.index(hi);
    const double d0 = display.jndMin().value, d1 = display.jndMax().value;
    const double gain = j1 > j0 ? (d1 - d0) / (j1 - j0) : 0.0;
    Image out(lum.width, lum.height, 1);
    parallelFor(0, static_cast<std::ptrdiff_t>(lum.pixels()), [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i) {
            const float v = lum.data[i];
            const double j = std::isfinite(v) ? t.index(v) : (v > 0 ? j1 : j0);
            // A constant image (j1 == j0) lands mid-range rather than at black.
            const double jd = gain > 0 ? d0 + (j - j0) * gain : 0.5 * (d0 + d1);
            out.data[i] = static_cast<float>(gsdfLuminance({std::clamp(jd, d0, d1)}).cd_m2);
        }
    }, 4096);
    return out;
}

DriveImage driveSdr(const Image& lum, const DisplayProfile& display) {
    // Nearest DDL in log luminance, i.e. in JND to within the table's spacing.
    const ThresholdIndex nearest(geometricMidpoints(sdrTable(display)));
    DriveImage out{lum.width, lum.height, display.spec().panel.bits, std::vector<std::uint16_t>(lum.pixels())};
    parallelFor(0, static_cast<std::ptrdiff_t>(lum.pixels()), [&](std::ptrdiff_t a, std::ptrdiff_t b) {
        for (std::ptrdiff_t i = a; i < b; ++i) out.ddl[i] = static_cast<std::uint16_t>(nearest(lum.data[i]));
    }, 4096);
    return out;
}

Image simulateSdr(const DriveImage& d, const DisplayProfile& display) {
    const auto L = sdrTable(display);
    Image out(d.width, d.height, 1);
    for (size_t i = 0; i < d.ddl.size(); ++i) out.data[i] = static_cast<float>(L[d.ddl[i]]);
    return out;
}

std::vector<std::uint8_t> to8bit(const DriveImage& d) {
    std::vector<std::uint8_t> out(d.ddl.size());
    const int shift = std::max(0, d.bits - 8);
    for (size_t i = 0; i < d.ddl.size(); ++i) out[i] = static_cast<std::uint8_t>(std::min(255, d.ddl[i] >> shift));
    return out;
}

}  // namespace hdrvr
