#pragma once
// What a rendered luminance image holds, in the unit that is perceived (JNDs). Comparing two images
// is compareInJnd (hdr/perception/jnd_error.h), the one comparison every layer uses.
#include "hdr/display/display_profile.h"
#include "core/image.h"

#include <cstddef>

namespace hdrvr {

// NaN/Inf pixels in `image`.
size_t nonFiniteCount(const Image& image);

// How much of a display's JND budget an image uses.
struct JndUsage {
    double level_min = 0, level_max = 0;  // perceived levels of the darkest and brightest pixel (clamped)
    double span_jnd = 0;                  // level_max − level_min
    int distinct_levels = 0;              // integer JND levels that at least one pixel falls in
};
JndUsage jndUsage(const Image& luminance, const DisplayProfile& profile);

}  // namespace hdrvr
