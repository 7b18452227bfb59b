#include "app/viewer/synthetic_head.h"

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

namespace {
// Normalised ellipsoid radius of (x, y, z) for semi-axes (a, b, c) centred at (cx, cy, cz).
double ell(double x, double y, double z, double a, double b, double c, double cx = 0, double cy = 0, double cz = 0) {
    const double u = (x - cx) / a, v = (y - cy) / b, w = (z - cz) / c;
    return std::sqrt(u * u + v * v + w * w);
}

float headHu(double x, double y, double z) {
    // LPS mm, head centred at the origin: x left, y posterior, z superior.
    const double outer = ell(x, y, z, 75, 92, 95);
    if (outer > 1) return -1000.f;
    if (outer > 0.97) return 40.f;                     // skin
    if (outer > 0.94) return -90.f;                    // subcutaneous fat
    if (outer > 0.86) {                                // skull: cortical tables and diploë
        return (outer > 0.92 || outer < 0.88) ? 1400.f : 650.f;
    }
    if (ell(x, y, z, 10, 16, 10, 0, -70, -40) < 1) return -950.f;  // frontal sinus (air)
    for (int k = -3; k <= 3; ++k)                                  // teeth along the front
        if (ell(x, y, z, 5, 5, 8, 12.0 * k, -60 + 1.2 * k * k, -78) < 1) return 2500.f;
    if (ell(x, y, z, 6, 22, 12, -9, 0, 12) < 1 || ell(x, y, z, 6, 22, 12, 9, 0, 12) < 1) return 6.f;  // ventricles
    const double inner = ell(x, y, z, 62, 78, 80);
    return inner < 0.75 ? 30.f : 42.f;  // white matter inside, grey matter cortex
}
}  // namespace

Volume syntheticHead(int n) {
    Volume v;
    const int nz = std::max(2, 3 * n / 4);
    v.dims = {n, n, nz};
    const double fov = 220.0;
    v.spacing_mm = {fov / n, fov / n, fov / nz};
    v.origin_mm = {-fov / 2 + v.spacing_mm[0] / 2, -fov / 2 + v.spacing_mm[1] / 2, -fov / 2 + v.spacing_mm[2] / 2};
    v.modality = "CT";
    v.values_hu = true;  // analytic HU
    v.description = "synthetic head";
    v.hu.resize(v.voxelCount());
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double x = v.origin_mm[0] + i * v.spacing_mm[0];
                const double y = v.origin_mm[1] + j * v.spacing_mm[1];
                const double z = v.origin_mm[2] + k * v.spacing_mm[2];
                v.hu[v.index(i, j, k)] = headHu(x, y, z);
            }
    return v;
}

}  // namespace hdrvr::viewer
