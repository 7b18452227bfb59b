#pragma once
// Comparing luminance images in the unit that is perceived: JNDs (GSDF index differences).
#include "hdr/display/display_profile.h"
#include "core/image.h"
#include "hdr/display/present.h"

#include <cstdint>
#include <vector>

namespace hdrvr {

// |j(a) − j(b)| per pixel through the GSDF (jndTable), over the pixels where mask is non-zero (all
// when mask is null). Throws Error when the sizes differ. Non-finite pixels count as an error of +Inf.
JndErrorStats jndDifference(const Image& a, const Image& b, const std::vector<std::uint8_t>* mask = nullptr);

size_t nonFiniteCount(const Image& image);

// How much of a display's JND budget an image uses.
struct JndUsage {
    double level_min = 0, level_max = 0;  // perceived levels of the darkest and brightest pixel (clamped)
    double span_jnd = 0;                  // level_max − level_min
    int distinct_levels = 0;              // integer JND levels that at least one pixel falls in
};
JndUsage jndUsage(const Image& luminance, const DisplayProfile& profile);

}  // namespace hdrvr
