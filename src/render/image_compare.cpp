#include "render/image_compare.h"

#include "hdr/perception/gsdf.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace hdrvr {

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
