#include "hdr/perception/jnd_error.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

namespace hdrvr {

void JndErrorHistogram::merge(const JndErrorHistogram& other) {
    for (size_t i = 0; i < bins_.size(); ++i) bins_[i] += other.bins_[i];
}

double JndErrorHistogram::p99(size_t count, double max) const {
    if (count == 0) return 0.0;
    const auto binTop = [](size_t i) { return i < kFineBins ? (i + 1) * kFine : kSplit + (i - kFineBins + 1) * kCoarse; };
    const size_t rank = static_cast<size_t>(std::ceil(0.99 * count));
    size_t acc = 0;
    for (size_t i = 0; i < bins_.size(); ++i) {
        acc += bins_[i];
        if (acc >= rank) return std::min(binTop(i), max);
    }
    return max;
}

JndError compareInJnd(const Image& test, const Image& ref, Image* map) {
    if (test.width != ref.width || test.height != ref.height || test.channels != 1 || ref.channels != 1)
        throw Error("JND comparison: images are " + std::to_string(test.width) + "x" + std::to_string(test.height) +
                    " and " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                    "; expected the same size, one channel each");
    JndError out;
    const size_t n = ref.pixels();
    if (n == 0) return out;
    if (map) *map = Image(ref.width, ref.height, 1);
    const auto& table = jndTable();
    std::mutex merge;
    JndErrorHistogram hist;
    double sum = 0, worst = -1;
    size_t worstAt = 0, nonfinite = 0;
    parallelFor(0, static_cast<std::ptrdiff_t>(ref.height), [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        JndErrorHistogram h;
        double s = 0, w = -1;
        size_t wAt = 0, bad = 0;
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
            for (int x = 0; x < ref.width; ++x) {
                const size_t i = static_cast<size_t>(y) * ref.width + x;
                const float a = test.data[i], b = ref.data[i];
                if (!std::isfinite(a) || !std::isfinite(b)) {
                    ++bad;
                    continue;
                }
                const double e = std::abs(table.index(a) - table.index(b));
                if (map) map->data[i] = static_cast<float>(e);
                s += e;
                if (e > w) { w = e; wAt = i; }
                h.add(e);
            }
        }
        std::lock_guard lock(merge);
        hist.merge(h);
        sum += s;
        nonfinite += bad;
        if (w > worst) { worst = w; worstAt = wAt; }
    }, 16);
    const size_t finite = n - nonfinite;
    out.nonfinite = nonfinite;
    out.max = std::max(worst, 0.0);
    if (nonfinite) out.max = std::max(out.max, 1e9);  // a NaN on screen is as wrong as it gets
    out.worst_x = static_cast<int>(worstAt % ref.width);
    out.worst_y = static_cast<int>(worstAt / ref.width);
    out.mean = finite ? sum / finite : 0.0;
    out.p99 = hist.p99(finite, out.max);
    if (map && nonfinite) {
        for (size_t i = 0; i < n; ++i)
            if (!std::isfinite(test.data[i]) || !std::isfinite(ref.data[i])) map->data[i] = 1e9f;
    }
    return out;
}

}  // namespace hdrvr
