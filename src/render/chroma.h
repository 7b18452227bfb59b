#pragma once
// Chroma (paper §3.1.1): the renderer carries CIE a*, b* next to luminance; L* follows from the
// luminance relative to the display's white (its peak), so colour never changes the luminance.
#include "core/image.h"

namespace hdrvr {

// Linear Rec. 709 / sRGB RGB in cd/m² (3 channels) with Y = `luminance` exactly (before clipping
// negative components to 0, which are counted in *clipped when given). White = D65 at white_cd_m2.
Image labChromaToLinearRgb(const Image& luminance, const Image& a_star, const Image& b_star, double white_cd_m2,
                           size_t* clipped = nullptr);

}  // namespace hdrvr
