#include "dicom/stack_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

namespace hdrvr::dicom {

namespace {
Vec3 normalized(Vec3 v) {
    const double n = std::sqrt(dot(v, v));
    if (n > 0)
        for (double& c : v) c /= n;
    return v;
}
std::string mm(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}
}  // namespace

StackGeometry sortAndMeasureStack(std::vector<FrameHeader>& frames) {
    StackGeometry g;
    if (frames.empty()) return g;
    g.hasGeometry = std::all_of(frames.begin(), frames.end(), [](const FrameHeader& f) { return f.position && f.orientation; });
    if (const auto& o = frames.front().orientation) {
        g.row = normalized({(*o)[0], (*o)[1], (*o)[2]});
        g.column = normalized({(*o)[3], (*o)[4], (*o)[5]});
        g.normal = normalized(cross(g.row, g.column));
        if (dot(g.normal, g.normal) < 0.5) {  // degenerate orientation: parallel or zero cosines
            g.row = {1, 0, 0};
            g.column = {0, 1, 0};
            g.normal = {0, 0, 1};
            g.hasGeometry = false;
        }
    }
    if (const auto& ps = frames.front().pixelSpacing) {
        if ((*ps)[0] > 0 && (*ps)[1] > 0) {
            g.rowSpacing = (*ps)[0];
            g.columnSpacing = (*ps)[1];
        }
    }
    if (!g.hasGeometry) {
        // No sortable geometry: keep scan order; the loader refuses stacks of more than one frame.
        g.along.assign(frames.size(), 0.0);
        return g;
    }
    std::stable_sort(frames.begin(), frames.end(), [&](const FrameHeader& a, const FrameHeader& b) {
        return dot(*a.position, g.normal) < dot(*b.position, g.normal);
    });
    for (const auto& f : frames) g.along.push_back(dot(*f.position, g.normal));
    const size_t n = frames.size();
    if (n < 2) return g;
    for (size_t k = 0; k + 1 < n; ++k) g.gaps.push_back(g.along[k + 1] - g.along[k]);
    g.meanSpacing = (g.along.back() - g.along.front()) / static_cast<double>(n - 1);
    // The regular spacing: the smallest gap that occurs at least twice (to 0.01 mm); a single odd
    // gap (GE's 1.14 mm step) is then reported, not taken as the grid.
    std::map<long long, int> counts;
    for (double d : g.gaps) counts[std::llround(d * 100)]++;
    std::vector<double> sorted = g.gaps;
    std::sort(sorted.begin(), sorted.end());
    g.sliceSpacing = sorted[sorted.size() / 2];
    for (const auto& [key, count] : counts)
        if (count >= 2 && key > 0) {
            // Average of the gaps in that bin, so the spacing keeps the positions' precision.
            double sum = 0;
            int m = 0;
            for (double d : g.gaps)
                if (std::llround(d * 100) == key) sum += d, ++m;
            g.sliceSpacing = sum / m;
            break;
        }
    if (n == 2) g.sliceSpacing = g.gaps[0];
    const double tol = std::max(0.01, 0.01 * g.sliceSpacing);
    // Runs of equal irregular gaps are reported once ("gaps of 7.00 mm between slices 15 … 28").
    for (size_t k = 0; k < g.gaps.size();) {
        const double d = g.gaps[k];
        if (std::abs(d - g.sliceSpacing) <= tol) {
            ++k;
            continue;
        }
        g.uniform = false;
        size_t e = k + 1;
        while (e < g.gaps.size() && std::abs(g.gaps[e] - d) <= tol) ++e;
        const double ratio = g.sliceSpacing > 0 ? d / g.sliceSpacing : 0;
        std::string note = (e - k > 1 ? std::to_string(e - k) + " gaps of " : "gap ") + mm(d) + " mm between slices " +
                           std::to_string(k + 1) + " and " + std::to_string(e + 1) + " (at " + mm(g.along[k]) + " … " +
                           mm(g.along[e]) + " mm on the normal), expected " + mm(g.sliceSpacing) + " mm";
        if (ratio > 1.5 && std::abs(ratio - std::round(ratio)) < 0.1) {
            const int missing = static_cast<int>(std::lround(ratio) - 1) * static_cast<int>(e - k);
            g.missingSlices += missing;
            note += ": " + std::to_string(missing) + " missing slice" + (missing > 1 ? "s" : "");
        }
        g.gapNotes.push_back(note);
        k = e;
    }
    const Vec3 first = *frames.front().position, last = *frames.back().position;
    const Vec3 step = normalized({last[0] - first[0], last[1] - first[1], last[2] - first[2]});
    if (dot(step, step) > 0.5) {
        const double c = std::min(1.0, std::abs(dot(step, g.normal)));
        g.tiltDeg = std::acos(c) * 180.0 / 3.14159265358979323846;
        g.tilted = std::abs(g.tiltDeg) > 0.01;
    }
    return g;
}

}  // namespace hdrvr::dicom
