#pragma once
// DICOM PS3.14 Grayscale Standard Display Function (GSDF) and its extensions.
//
// Inside the standard's range (j in [1, 1023], 0.05..3993 cd/m²) the forward map is PS3.14 Eq. 1
// (a rational polynomial in ln j) and the inverse is the exact numerical inverse of Eq. 1, not the
// Eq. 2 polynomial: Eq. 2 is an approximation that disagrees with Eq. 1 by up to ~0.1 JND in range
// and by 2.4 JND at 8500 cd/m² (the paper's 1139 JNDs come from inverting Eq. 1).
//
// Extensions, both flagged through GsdfRegion so reports can count them:
//  - above j = 1023 (3993 cd/m²): Eq. 1 itself, continued; it stays smooth and strictly increasing,
//    and its numerical inverse gives 1139.1 JND at 8500 cd/m² as in the paper (§2.3).
//  - below j = 1 (0.05 cd/m²): the de Vries–Rose law, where the threshold grows with the square root of
//    luminance (ΔL ∝ √L), the regime Barten's model tends to at low luminance. With
//    dj/dL = 1/(c·√L) matched to Eq. 1's slope at j = 1, j(L) = 1 − 2(√L₁ − √L)/c: monotone,
//    C1-continuous at j = 1, and finite at L = 0 (j ≈ −17.6). Indices below that map to 0 cd/m².
#include "core/units.h"

#include <cstdint>
#include <vector>

namespace hdrvr {

enum class GsdfRegion : std::uint8_t {
    Below,     // below 0.05 cd/m²: de Vries–Rose extension
    Standard,  // PS3.14 range
    Above,     // above 3993 cd/m²: Eq. 1 continued
};

inline constexpr double kGsdfIndexMin = 1.0;     // PS3.14: j = 1 ↔ 0.05 cd/m²
inline constexpr double kGsdfIndexMax = 1023.0;  // PS3.14: j = 1023 ↔ 3993.4 cd/m²

// PS3.14 Eq. 1 with the extensions above. Finite for every finite j; NaN in gives 0 cd/m².
Luminance gsdfLuminance(JndIndex j);

// Exact inverse of gsdfLuminance. Finite for every L >= 0 (0, denormals included); negative or NaN
// luminance is treated as 0; +Inf gives the index of the largest finite double.
JndIndex gsdfIndex(Luminance L);

// The index of black: gsdfIndex(0 cd/m²).
JndIndex gsdfIndexAtZero();

GsdfRegion gsdfRegion(Luminance L);

// PS3.14 Eq. 2, the standard's own polynomial approximation of the inverse. Kept for comparisons with
// DCMTK (DiGSDFunction::getJNDIndex) and the standard's table; hdrvr never uses it to compute.
double gsdfIndexEq2(Luminance L);

// A fast, tabulated gsdfIndex for whole images: piecewise-cubic in log10 L over 1e-6..1e7 cd/m²,
// within 1e-6 JND of gsdfIndex there (tested); the exact function outside it. Thread-safe after
// construction; build it once.
class JndTable {
public:
    JndTable();
    double index(double L_cd_m2) const;
    double luminance(double jnd) const;

private:
    static constexpr double kLogMin = -6.0, kLogMax = 7.0;
    static constexpr int kSamples = 1 << 14;
    double step_ = 0.0;
    double jAtZero_ = 0.0;
    std::vector<double> jnd_;  // j at log10 L = kLogMin + i·step_
    std::vector<double> slope_;  // dj/d(log10 L) at the same points (Hermite interpolation)
    double jMin_ = 0.0, jMax_ = 0.0;
};

// The shared instance (built on first use).
const JndTable& jndTable();

}  // namespace hdrvr
