#include "render/image_compare.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hdrvr {

JndErrorStats jndDifference(const Image& a, const Image& b, const std::vector<std::uint8_t>* mask) {
    if (a.width != b.width || a.height != b.height || a.channels != 1 || b.channels != 1)
        throw Error("JND difference: images of " + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " +
                    std::to_string(b.width) + "x" + std::to_string(b.height) + "; expected equal one-channel images");
    const auto& table = jndTable();
    std::vector<double> err;
    err.reserve(a.pixels());
    JndErrorStats s;
    double sum = 0;
    for (size_t i = 0; i < a.pixels(); ++i) {
        if (mask && !(*mask)[i]) continue;
        double e = std::numeric_limits<double>::infinity();
        if (std::isfinite(a.data[i]) && std::isfinite(b.data[i]))
            e = std::abs(table.index(std::max(0.0f, a.data[i])) - table.index(std::max(0.0f, b.data[i])));
        if (err.empty() || e > s.max) {
            s.max = e;
            s.worst_x = int(i % a.width);
            s.worst_y = int(i / a.width);
        }
        err.push_back(e);
        sum += e;
    }
    if (err.empty()) return s;
    s.mean = sum / double(err.size());
    const size_t k = std::min(err.size() - 1, static_cast<size_t>(std::ceil(0.99 * double(err.size()))) - 1);
    std::nth_element(err.begin(), err.begin() + k, err.end());
    s.p99 = err[k];
    return s;
}

size_t nonFiniteCount(const Image& image) {
    return static_cast<size_t>(std::count_if(image.data.begin(), image.data.end(), [](float v) { return !std::isfinite(v); }));
}

JndUsage jndUsage(const Image& L, const DisplayProfile& profile) {
    JndUsage u;
    if (L.data.empty()) return u;
    const auto& table = jndTable();
    const double steps = profile.jndMax().value - profile.jndMin().value;
    std::vector<std::uint8_t> seen(static_cast<size_t>(steps) + 2, 0);
    u.level_min = std::numeric_limits<double>::infinity();
    u.level_max = -u.level_min;
    for (float v : L.data) {
        const double lvl = std::isfinite(v) ? std::clamp(table.index(std::max(0.0f, v)) - profile.jndMin().value, 0.0, steps)
                                            : 0.0;
        u.level_min = std::min(u.level_min, lvl);
        u.level_max = std::max(u.level_max, lvl);
        seen[static_cast<size_t>(lvl)] = 1;
    }
    u.span_jnd = u.level_max - u.level_min;
    u.distinct_levels = static_cast<int>(std::count(seen.begin(), seen.end(), 1));
    return u;
}

}  // namespace hdrvr
