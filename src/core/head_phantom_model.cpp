#include "core/head_phantom_model.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {

namespace {
// Ellipsoid test: (x−cx)²/a² + … ≤ 1.
double ell(double x, double y, double z, double cx, double cy, double cz, double a, double b, double c) {
    const double dx = (x - cx) / a, dy = (y - cy) / b, dz = (z - cz) / c;
    return dx * dx + dy * dy + dz * dz;
}

}  // namespace

float headPhantomHu(double x, double y, double z) {
    // Tissue HU: typical values for head CT (air −1000, fat −100, CSF 5, white 28, grey 40,
    // soft tissue/skin 50, diploë 600, cortical bone 1500, enamel/dentine ~2800).
    // Head outline: ellipsoid 76 (L–R) × 96 (A–P) × 110 (S–I) mm semi-axes, centred at the origin;
    // LPS, so anterior (face) is −y and superior is +z.
    const double head = ell(x, y, z, 0, 0, 0, 76, 96, 110);
    double hu = -1000;
    if (head <= 1) {
        hu = 50;                                                           // skin / scalp soft tissue
        if (ell(x, y, z, 0, 0, 0, 73, 93, 107) <= 1) hu = -100;            // subcutaneous fat
        if (ell(x, y, z, 0, 0, 0, 71, 91, 105) <= 1) hu = 1500;            // outer table of the skull
        if (ell(x, y, z, 0, 0, 0, 69, 89, 103) <= 1) hu = 600;             // diploë
        if (ell(x, y, z, 0, 0, 0, 67.5, 87.5, 101.5) <= 1) hu = 1500;      // inner table
        if (ell(x, y, z, 0, 0, 0, 66, 86, 100) <= 1) {
            hu = 5;                                                        // CSF in the subarachnoid space
            if (ell(x, y, z, 0, 0, 0, 64, 84, 98) <= 1) hu = 40;           // grey matter
            if (ell(x, y, z, 0, 2, 8, 52, 70, 78) <= 1) hu = 28;           // white matter
            // Lateral ventricles: two tilted ellipsoids either side of the midline.
            if (ell(x, y, z, -11, 5, 15, 7, 32, 12) <= 1 || ell(x, y, z, 11, 5, 15, 7, 32, 12) <= 1) hu = 5;
        }
        // Face and skull base below z = −40: soft tissue with bone, sinuses and teeth.
        if (z < -40 && y < 10 && head <= 1 && ell(x, y, z, 0, 0, 0, 66, 86, 100) > 1) hu = 50;
        // Frontal sinus: air in a bone shell, anterior and above the orbits.
        if (ell(x, y, z, 0, -84, 30, 18, 8, 10) <= 1) hu = 1200;
        if (ell(x, y, z, 0, -84, 30, 15, 5, 7) <= 1) hu = -1000;
        // Maxillary sinuses: paired air cavities in bone, below the orbits.
        for (const double side : {-28.0, 28.0}) {
            if (ell(x, y, z, side, -52, -46, 17, 22, 15) <= 1) hu = 900;
            if (ell(x, y, z, side, -52, -46, 14, 19, 12) <= 1) hu = -1000;
        }
        // Teeth: a dense horseshoe (upper dental arch) low and anterior, inside the 160 mm slab.
        const double r = std::hypot(x / 34.0, (y + 30) / 36.0);
        if (z > -76 && z < -62 && y < -40 && r > 0.82 && r < 1.0) hu = 2800;
    }
    return static_cast<float>(std::clamp(std::round(hu), -1024.0, 3071.0));
}

float headPhantomVoxelHu(double x, double y, double z, const std::array<double, 3>& size) {
    constexpr int S = 4;  // sub-samples per axis
    const float centre = headPhantomHu(x, y, z);
    const double e = 0.5 - 0.5 / S;  // the outermost sub-samples, as a fraction of the voxel size
    bool uniform = true;
    for (int c = 0; c < 8 && uniform; ++c)
        uniform = headPhantomHu(x + ((c & 1) ? e : -e) * size[0], y + ((c & 2) ? e : -e) * size[1],
                                z + ((c & 4) ? e : -e) * size[2]) == centre;
    if (uniform) return centre;
    double sum = 0;
    for (int k = 0; k < S; ++k)
        for (int j = 0; j < S; ++j)
            for (int i = 0; i < S; ++i)
                sum += headPhantomHu(x + ((i + 0.5) / S - 0.5) * size[0], y + ((j + 0.5) / S - 0.5) * size[1],
                                     z + ((k + 0.5) / S - 0.5) * size[2]);
    return static_cast<float>(std::clamp(std::round(sum / (S * S * S)), -1024.0, 3071.0));
}

}  // namespace hdrvr
