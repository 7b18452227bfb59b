#include "hdr/display/present.h"

#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "core/format_number.h"
#include "hdr/perception/gsdf.h"
#include "hdr/perception/jnd_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace hdrvr {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Clamps the request to what the display can show at the eye and counts what needed it.
Image clampToDisplay(const Image& in, const DisplayProfile& p, InputCensus& c) {
    const float lo = static_cast<float>(p.minLuminance().cd_m2), hi = static_cast<float>(p.maxLuminance().cd_m2);
    const double stdLo = gsdfLuminance({kGsdfIndexMin}).cd_m2, stdHi = gsdfLuminance({kGsdfIndexMax}).cd_m2;
    Image out(in.width, in.height, 1);
    for (size_t i = 0; i < in.pixels(); ++i) {
        float v = in.data[i];
        if (!std::isfinite(v)) {
            ++c.nonfinite;
            v = v > 0 ? hi : lo;  // +Inf → peak; NaN and −Inf → black
        } else {
            if (v < stdLo || v > stdHi) ++c.extrapolated;
        }
        if (v < lo) { ++c.below_black; v = lo; }
        if (v > hi) { ++c.above_peak; v = hi; }
        out.data[i] = v;
    }
    return out;
}

std::string percent(size_t n, size_t of) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(1) << 100.0 * double(n) / double(std::max<size_t>(of, 1)) << " %";
    return o.str();
}

// The warning for a frame shown visibly wrong, naming the causes by their share of the pixels.
void warn(DisplayFrame& f, const DisplayProfile& p) {
    const size_t n = static_cast<size_t>(f.width) * f.height;
    const double p99 = f.jnd_error_stats.p99;
    const bool errorHigh = p99 > kWarnP99Jnd, clipHigh = double(f.clipped_pixels) > kWarnClippedFraction * double(n);
    if (!errorHigh && !clipHigh) return;
    std::ostringstream o;
    o << std::fixed << std::setprecision(1) << "display " << p.name() << ": JND error p99 " << p99 << " (warning above "
      << kWarnP99Jnd << " JND), " << percent(f.clipped_pixels, n) << " of pixels clipped (warning above "
      << 100 * kWarnClippedFraction << " %)";
    std::vector<std::pair<size_t, std::string>> causes;
    const auto& s = p.spec();
    if (f.clipped_halo)
        causes.push_back({f.clipped_halo, "halo: darker than the panel's " + formatNumber(s.panel.contrast) +
                                              ":1 contrast allows under the backlight"});
    if (f.clipped_backlight_dim)
        causes.push_back({f.clipped_backlight_dim, "brighter than their backlight shows through the open panel (the "
                                                   "panel's contrast under the backlight)"});
    if (f.census.above_peak)
        causes.push_back({f.census.above_peak, "above peak: asked for more than " + formatNumber(p.maxLuminance().cd_m2) + " cd/m²"});
    if (f.census.below_black)
        causes.push_back({f.census.below_black, "below black: asked for less than " + formatNumber(p.minLuminance().cd_m2) + " cd/m²"});
    std::stable_sort(causes.begin(), causes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    if (causes.empty()) o << "; no pixel clipped: the error is the drive quantization";
    for (size_t i = 0; i < causes.size(); ++i) o << (i ? ", " : "; ") << percent(causes[i].first, n) << " " << causes[i].second;
    f.warnings.push_back(o.str());
}

void finish(DisplayFrame& f, const DisplayProfile& p) {
    Image map;
    f.jnd_error_stats = compareInJnd(f.simulated, f.target, nullptr, &map);
    f.jnd_error = std::move(map);
    // Pixels the display could not show as asked: outside its range, plus what the display path clipped.
    f.clipped_pixels += f.census.below_black + f.census.above_peak;
    warn(f, p);
}

}  // namespace

DisplayFrame presentFrame(const Image& luminance, const DisplayProfile& profile, const PresentOptions& options) {
    if (luminance.width < 1 || luminance.height < 1)
        throw InputError("present: the image is " + std::to_string(luminance.width) + "x" + std::to_string(luminance.height) +
                         "; expected at least 1x1 pixels");
    if (luminance.channels != 1) throw InputError("present: expected a one-channel luminance image");
    const auto t0 = Clock::now();
    DisplayFrame f;
    f.kind = profile.kind();
    f.width = luminance.width;
    f.height = luminance.height;
    // Fractions from where the time goes for a 4K dual-modulation frame; the JND error map (finish) is
    // the largest part.
    const auto report = [&](double fraction) {
        if (options.progress && !options.progress(fraction, "present")) throw Cancelled();
    };
    report(0);
    f.target = clampToDisplay(luminance, profile, f.census);
    report(0.15);
    displayProcessor(profile).present(f, profile, options, report);
    report(0.6);
    finish(f, profile);
    report(1);
    f.seconds_total = since(t0);
    return f;
}

}  // namespace hdrvr
