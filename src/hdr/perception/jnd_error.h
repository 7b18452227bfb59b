#pragma once
// Error as it reaches a screen, in JNDs: |gsdfIndex(test) − gsdfIndex(reference)| per pixel.
#include "core/image.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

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

// The histogram compareInJnd takes its p99 from (1e-3 JND bins up to 10 JND, 0.1 JND bins up to
// 2000 JND), for callers that compute per-pixel errors themselves and must score them exactly as
// compareInJnd would. Counts merge exactly in any order, so the p99 is the same for any thread count.
class JndErrorHistogram {
public:
    JndErrorHistogram() : bins_(kBins + 1, 0) {}
    void add(double e) { ++bins_[binOf(e)]; }
    void merge(const JndErrorHistogram& other);
    // The 99th percentile of the `count` errors added (0 when none), never above `max`.
    double p99(size_t count, double max) const;

private:
    static constexpr double kFine = 1e-3, kCoarse = 0.1, kSplit = 10.0;
    static constexpr int kFineBins = 10000, kBins = kFineBins + 19900;
    static size_t binOf(double e) {
        if (e < kSplit) return static_cast<size_t>(e / kFine);
        return std::min<size_t>(kFineBins + static_cast<size_t>((e - kSplit) / kCoarse), kBins);
    }
    std::vector<std::uint32_t> bins_;
};

}  // namespace hdrvr
