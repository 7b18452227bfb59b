#include "render/slice_measure.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace hdrvr {

namespace {

bool finite(const Vec3& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

std::string point(const Vec3& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p[0], p[1], p[2]);
    return buf;
}

constexpr double kMaxSemiAxisMm = 1e5;
constexpr double kMaxSamples = 4e6;

}  // namespace

double distanceMm(const Vec3& a, const Vec3& b) {
    if (!finite(a) || !finite(b)) throw InputError("distance: an end point is not finite (expected mm, LPS)");
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

RoiStats ellipseRoiStats(const Volume& v, const EllipseRoi& roi) {
    if (v.voxelCount() == 0 || v.hu.size() != v.voxelCount()) throw InputError("ROI: the volume is empty");
    if (!finite(roi.centre)) throw InputError("ROI: the centre is not finite (expected mm, LPS)");
    for (const double s : {roi.semi_right_mm, roi.semi_down_mm})
        if (!(s > 0) || !(s <= kMaxSemiAxisMm))
            throw InputError("ROI: semi-axis " + std::to_string(s) + " mm; expected more than 0 and at most " +
                             std::to_string(int(kMaxSemiAxisMm)) + " mm");
    const double a = roi.semi_right_mm, b = roi.semi_down_mm;
    const double finest = *std::min_element(v.spacing_mm.begin(), v.spacing_mm.end());
    double h = std::min(finest / 2, std::min(a, b) / 8);
    h = std::max(h, std::sqrt(std::numbers::pi * a * b / kMaxSamples));
    const PlaneFrame f = planeFrame(roi.plane);
    const int nx = int(std::floor(a / h)), ny = int(std::floor(b / h));
    RoiStats out;
    out.plane = roi.plane;
    out.pitch_mm = h;
    std::vector<double> values;
    // A grid symmetric about the centre (the centre is a sample), so a linear field's mean is exact.
    for (int j = -ny; j <= ny; ++j)
        for (int i = -nx; i <= nx; ++i) {
            const double x = i * h, y = j * h;
            if ((x / a) * (x / a) + (y / b) * (y / b) > 1) continue;
            Vec3 p = roi.centre;
            for (int d = 0; d < 3; ++d) p[d] += x * f.right[d] + y * f.down[d];
            if (const auto value = sampleVolume(v, p)) {
                values.push_back(*value);
            } else {
                ++out.outside;
            }
        }
    if (values.empty())
        throw InputError("ROI: the ellipse at " + point(roi.centre) + " mm on the " + toString(roi.plane) +
                         " plane lies outside the volume");
    out.samples = values.size();
    double sum = 0;
    out.min = out.max = values.front();
    for (const double x : values) sum += x, out.min = std::min(out.min, x), out.max = std::max(out.max, x);
    out.mean = sum / double(values.size());
    double ss = 0;
    for (const double x : values) ss += (x - out.mean) * (x - out.mean);
    out.sd = std::sqrt(ss / double(values.size()));
    out.area_mm2 = std::numbers::pi * a * b * double(out.samples) / double(out.samples + out.outside);
    return out;
}

}  // namespace hdrvr
