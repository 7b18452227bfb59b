#pragma once
// Display processing: from an absolute-luminance image to what a display needs, through one
// DisplayProfile (STYLE.md §3). Renderers know nothing of this; this knows nothing of volumes.
// The profile's kind picks its processor (hdr/display/, one file per kind):
//   dual-modulation → backlight drive + panel drive (Seetzen et al. 2004), forward-simulated
//   pq              → SMPTE ST 2084 code values
//   sdr             → drive levels through the panel response (gamma, GSDF-calibrated or measured),
//                     after mapping the image's JND range onto the display's (jndRangeMap)
// Every path ends in a forward model of the display and a per-pixel error in JND against the target.
#include "hdr/display/display_profile.h"
#include "hdr/display/dual_modulation.h"
#include "core/image.h"
#include "hdr/perception/jnd_error.h"
#include "core/progress.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hdrvr {

struct InputCensus {
    size_t nonfinite = 0;      // NaN/Inf pixels (treated as black for NaN/−Inf, peak for +Inf)
    size_t below_black = 0;    // clipped to the display's black (L'min)
    size_t above_peak = 0;     // clipped to the display's peak (L'max)
    size_t extrapolated = 0;   // outside 0.05..3993 cd/m²: the GSDF extension was used for them
};

struct DisplayFrame {
    DisplayKind kind;
    int width = 0, height = 0;
    // dual-modulation: backlight drive values (backlight cols × rows) and panel drive values (image size)
    int backlight_cols = 0, backlight_rows = 0;
    std::vector<std::uint16_t> backlight_drive;
    std::vector<std::uint16_t> panel_drive;  // dual-modulation and sdr: DDL; pq: code values
    Image simulated;  // what the display would show, at the eye, cd/m² (forward model)
    Image target;     // what was asked for, clamped to the display's range, cd/m²
    Image jnd_error;  // |j(simulated) − j(target)| per pixel
    JndErrorStats jnd_error_stats;  // compareInJnd(simulated, target)
    InputCensus census;
    size_t clipped_pixels = 0;  // pixels where the display could not reach the (clamped) target
    // dual-modulation: the part of clipped_pixels the backlight/panel split could not reach —
    // brighter than the backlight behind them, or darker than the panel's contrast allows under it (halo)
    size_t clipped_backlight_dim = 0, clipped_halo = 0;
    FactorizationMethod factorization = FactorizationMethod::JndOptimal;  // dual-modulation: which ran
    bool factorization_kept_seetzen = false;  // jnd-optimal found nothing better than Seetzen's backlight
    // When the frame is shown visibly wrong (see kWarnP99Jnd, kWarnClippedFraction), what and why.
    std::vector<std::string> warnings;
    double seconds_factorize = 0, seconds_forward = 0, seconds_total = 0;
};

// A frame gets a warning when its JND error p99 exceeds kWarnP99Jnd or more than kWarnClippedFraction
// of its pixels clip; the warning names the causes (halo under the backlight, backlight too dim,
// above peak, below black) with their share of the pixels.
inline constexpr double kWarnP99Jnd = 5.0;
inline constexpr double kWarnClippedFraction = 0.01;

struct PresentOptions {
    // sdr only: map the image's own JND range linearly onto the display's (true), or show absolute
    // luminance clipped to the display's range (false).
    bool jnd_range_map = false;
    int dual_modulation_iterations = 3;  // backlight refinement passes (Seetzen's, also jnd-optimal's start)
    FactorizationMethod factorization = FactorizationMethod::JndOptimal;
    ProgressCallback progress;  // "present", by fraction; false cancels (throws hdrvr::Cancelled)
};

// Throws InputError for an empty image, Cancelled when options.progress returns false. Never returns
// NaN: non-finite input pixels are counted.
DisplayFrame presentFrame(const Image& luminance, const DisplayProfile& profile, const PresentOptions& options = {});

}  // namespace hdrvr
