#include "hdr/perception/jnd_error.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

namespace hdrvr {

void JndErrorHistogram::merge(const JndErrorHistogram& other) {
    for (size_t i = 0; i < bins_.size(); ++i) bins_[i] += other.bins_[i];
}

size_t JndErrorHistogram::p99Rank(size_t count) { return (99 * count + 99) / 100; }

double JndErrorHistogram::p99(size_t count, double max) const {
    if (count == 0) return 0.0;
    // The open bin above 2000 JND has no top: a p99 there is the max.
    const auto binTop = [&](size_t i) {
        return i < kFineBins ? (i + 1) * kFine : i < kBins ? kSplit + (i - kFineBins + 1) * kCoarse : max;
    };
    const size_t rank = p99Rank(count);
    size_t acc = 0;
    for (size_t i = 0; i < bins_.size(); ++i) {
        acc += bins_[i];
        if (acc >= rank) return std::min(binTop(i), max);
    }
    return max;
}

JndErrorStats compareInJnd(const Image& got, const Image& expected, const std::vector<std::uint8_t>* mask, Image* map) {
    if (got.width != expected.width || got.height != expected.height || got.channels != 1 || expected.channels != 1)
        throw Error("JND comparison: images are " + std::to_string(got.width) + "x" + std::to_string(got.height) + " and " +
                    std::to_string(expected.width) + "x" + std::to_string(expected.height) +
                    "; expected the same size, one channel each");
    const size_t n = expected.pixels();
    if (mask && mask->size() != n)
        throw Error("JND comparison: the mask has " + std::to_string(mask->size()) + " entries; expected one per pixel (" +
                    std::to_string(n) + ")");
    JndErrorStats out;
    if (map) *map = Image(expected.width, expected.height, 1);
    if (n == 0) return out;
    const auto& table = jndTable();
    constexpr float kNotFinite = 1e9f;  // in the map: a NaN on screen is as wrong as it gets
    // Sums and maxima per row, combined in row order: the same figures for any thread count.
    const auto H = static_cast<size_t>(expected.height);
    std::vector<double> rowSum(H, 0.0), rowWorst(H, -1.0);
    std::vector<size_t> rowWorstAt(H, 0), rowScored(H, 0), rowBad(H, 0);
    std::mutex merge;
    JndErrorHistogram hist;
    parallelFor(0, static_cast<std::ptrdiff_t>(H), [&](std::ptrdiff_t y0, std::ptrdiff_t y1) {
        JndErrorHistogram h;
        for (std::ptrdiff_t y = y0; y < y1; ++y) {
            double s = 0, w = -1;
            size_t wAt = 0, scored = 0, bad = 0;
            for (int x = 0; x < expected.width; ++x) {
                const size_t i = static_cast<size_t>(y) * expected.width + x;
                if (mask && !(*mask)[i]) continue;
                const float a = got.data[i], b = expected.data[i];
                if (!std::isfinite(a) || !std::isfinite(b)) {
                    ++bad;
                    if (map) map->data[i] = kNotFinite;
                    continue;
                }
                const double e = std::abs(table.index(a) - table.index(b));
                if (map) map->data[i] = static_cast<float>(e);
                s += e;
                ++scored;
                if (e > w) { w = e; wAt = i; }
                h.add(e);
            }
            rowSum[y] = s;
            rowWorst[y] = w;
            rowWorstAt[y] = wAt;
            rowScored[y] = scored;
            rowBad[y] = bad;
        }
        std::lock_guard lock(merge);
        hist.merge(h);
    }, 16);
    double sum = 0, worst = -1;
    size_t worstAt = 0, compared = 0, nonfinite = 0;
    for (size_t y = 0; y < H; ++y) {
        sum += rowSum[y];
        compared += rowScored[y];
        nonfinite += rowBad[y];
        if (rowWorst[y] > worst) { worst = rowWorst[y]; worstAt = rowWorstAt[y]; }
    }
    out.compared = compared;
    out.nonfinite = nonfinite;
    if (compared == 0) return out;
    out.max = worst;
    out.worst_x = static_cast<int>(worstAt % expected.width);
    out.worst_y = static_cast<int>(worstAt / expected.width);
    out.worst_expected_cd_m2 = expected.data[worstAt];
    out.worst_got_cd_m2 = got.data[worstAt];
    out.mean = sum / double(compared);
    out.p99 = hist.p99(compared, out.max);
    return out;
}

}  // namespace hdrvr
