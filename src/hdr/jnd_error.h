#pragma once
// Error as it reaches a screen, in JNDs: |gsdfIndex(test) − gsdfIndex(reference)| per pixel.
#include "hdr/image.h"

#include <cstddef>

namespace hdrvr {

struct JndError {
    double mean = 0, p99 = 0, max = 0;
    int worst_x = 0, worst_y = 0;
    size_t nonfinite = 0;  // pixels where either image was NaN/Inf (counted, scored as the max error)
};

// Compares two luminance images (cd/m², same size, one channel). p99 is exact to 1e-3 JND below
// 10 JND and to 0.1 JND above. When `map` is given it receives the per-pixel error.
// Throws Error when the sizes differ.
JndError compareInJnd(const Image& test, const Image& reference, Image* map = nullptr);

}  // namespace hdrvr
