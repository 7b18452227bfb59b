#pragma once
// Fast monotone quantization: which interval of an increasing threshold list a value falls in.
// Used per pixel to pick drive levels and code values (nearest in log luminance, or ST 2084 rounding).
//
// A table indexed by the float's exponent and top 11 mantissa bits (log-spaced bins, 0.05% wide)
// gives the answer at the bin's start; a short forward scan finishes it. Exact: the result always
// equals std::upper_bound over the thresholds.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace hdrvr {

class ThresholdIndex {
public:
    ThresholdIndex() = default;
    // thresholds: increasing, finite. Values ≤ 0 are allowed only as the first entries.
    explicit ThresholdIndex(std::vector<float> thresholds) : thr_(std::move(thresholds)) {
        float lo = 0;
        for (float t : thr_)
            if (t > 0) { lo = t; break; }
        if (lo <= 0 || thr_.empty()) return;  // degenerate: fall back to binary search
        base_ = std::bit_cast<std::uint32_t>(lo) >> kShift;
        top_ = std::bit_cast<std::uint32_t>(thr_.back()) >> kShift;
        lut_.resize(top_ - base_ + 1);
        for (std::uint32_t b = base_; b <= top_; ++b)
            lut_[b - base_] = static_cast<std::uint32_t>(std::upper_bound(thr_.begin(), thr_.end(), std::bit_cast<float>(b << kShift)) - thr_.begin());
    }
    // Number of thresholds ≤ x (0 … size). NaN counts as below every threshold.
    std::uint32_t operator()(float x) const {
        if (!(x > 0) || lut_.empty()) {
            if (!(x == x)) return 0;
            return static_cast<std::uint32_t>(std::upper_bound(thr_.begin(), thr_.end(), x) - thr_.begin());
        }
        const std::uint32_t b = std::bit_cast<std::uint32_t>(x) >> kShift;
        if (b < base_) return static_cast<std::uint32_t>(std::upper_bound(thr_.begin(), thr_.end(), x) - thr_.begin());
        if (b > top_) return static_cast<std::uint32_t>(thr_.size());
        std::uint32_t c = lut_[b - base_];
        while (c < thr_.size() && thr_[c] <= x) ++c;
        return c;
    }

private:
    static constexpr int kShift = 12;  // keep 11 mantissa bits
    std::vector<float> thr_;
    std::vector<std::uint32_t> lut_;
    std::uint32_t base_ = 0, top_ = 0;
};

// Thresholds that pick, for an increasing table of positive levels, the level nearest in ratio
// (i.e. in log luminance): the geometric midpoints.
inline std::vector<float> geometricMidpoints(const std::vector<double>& levels) {
    std::vector<float> t;
    t.reserve(levels.size());
    for (size_t i = 0; i + 1 < levels.size(); ++i) t.push_back(static_cast<float>(std::sqrt(std::max(levels[i], 0.0) * levels[i + 1])));
    return t;
}

}  // namespace hdrvr
