#pragma once
// What the head phantom's specification (src/dicom/head_phantom.cpp) fixes for measurement tests,
// written out here so that the expected values do not come from the code under test: tissue HU and
// the left lateral ventricle's geometry.
namespace hdrvr::test {

inline constexpr double kWhiteMatterHu = 28, kCsfHu = 5;
// The left lateral ventricle: an axis-aligned ellipsoid centred at (−11, 5, 15) mm with semi-axes
// 7 (L–R), 32 (A–P) and 12 (S–I) mm, inside white matter.
inline constexpr double kVentricleX = -11, kVentricleY = 5, kVentricleZ = 15;
inline constexpr double kVentricleA = 7, kVentricleB = 32, kVentricleC = 12;

// The fraction of a disc of radius r lying inside a concentric ellipse of semi-axes a × b, by
// midpoint integration on a 0.01 mm grid (error < 1e-4).
inline double ellipseFractionOfDisc(double r, double a, double b) {
    const double h = 0.01;
    long in = 0, all = 0;
    for (double x = -r + h / 2; x < r; x += h)
        for (double y = -r + h / 2; y < r; y += h) {
            if (x * x + y * y > r * r) continue;
            ++all;
            in += (x / a) * (x / a) + (y / b) * (y / b) <= 1;
        }
    return double(in) / double(all);
}

}  // namespace hdrvr::test
