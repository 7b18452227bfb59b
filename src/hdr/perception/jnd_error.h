#pragma once
// Error as it reaches a screen, in JNDs: |gsdfIndex(got) − gsdfIndex(expected)| per pixel. The one
// image comparison of hdrvr: the display processing's report, the benchmarks, the CLI and the tests
// all measure with compareInJnd, so a p99 means the same thing wherever it is printed.
//
// p99 is the nearest-rank 99th percentile over the finite pixels: the ceil(0.99 · n)-th smallest of
// the n errors where both images are finite (inside the mask), read from JndErrorHistogram — the top
// of the bin that holds that error, capped at the largest error. So it is never below the exact
// nearest-rank value and at most one bin (1e-3 JND below 10 JND, 0.1 JND up to 2000 JND) above it:
// a bound tested against it is never optimistic. A histogram rather than a sort because its counts
// merge exactly in any order (the same p99 for any thread count, no copy of the image) and because
// the dual-modulation factorization decides between two backlights by this same p99 (JndErrorHistogram
// there), which must be the figure the report then shows.
//
// Pixels where either image is NaN or ±Inf are not scored: they are counted in `nonfinite`, beside
// the figures, and a caller that expects a finite image checks nonfinite == 0 (a number that could
// hide among the others — an Inf in the max, a NaN in the mean — is never the verdict).
#include "core/image.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hdrvr {

struct JndErrorStats {
    double mean = 0, p99 = 0, max = 0;  // JND, over the `compared` pixels (0 when there are none)
    // Where max is (the first such pixel in row order) and the two luminances there, cd/m².
    int worst_x = 0, worst_y = 0;
    double worst_expected_cd_m2 = 0, worst_got_cd_m2 = 0;
    size_t compared = 0;   // pixels scored: inside the mask, finite in both images
    size_t nonfinite = 0;  // pixels inside the mask where either image is NaN/Inf (not scored)
};

// Compares `got` with `expected` (luminance images, cd/m², same size, one channel; negative luminance
// counts as 0, as in gsdfIndex), over the pixels where `mask` is non-zero (all when it is null). When
// `map` is given it receives the per-pixel error in JND (0 outside the mask, 1e9 where a pixel is not
// finite). Throws Error when the sizes differ or the mask does not have one entry per pixel.
JndErrorStats compareInJnd(const Image& got, const Image& expected, const std::vector<std::uint8_t>* mask = nullptr,
                           Image* map = nullptr);

// The histogram compareInJnd takes its p99 from (1e-3 JND bins up to 10 JND, 0.1 JND bins up to
// 2000 JND, one open bin above), for callers that compute per-pixel errors themselves and must score
// them exactly as compareInJnd would. Counts merge exactly in any order, so the p99 is the same for
// any thread count.
class JndErrorHistogram {
public:
    JndErrorHistogram() : bins_(kBins + 1, 0) {}
    void add(double e) { ++bins_[binOf(e)]; }
    void merge(const JndErrorHistogram& other);
    // The p99 (as above) of the `count` errors added (0 when none); `max` is the largest of them.
    double p99(size_t count, double max) const;
    // The rank of the nearest-rank p99 among `count` sorted errors, 1-based: ceil(0.99 · count).
    static size_t p99Rank(size_t count);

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
