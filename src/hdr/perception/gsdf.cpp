#include "hdr/perception/gsdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hdrvr {
namespace {

// PS3.14 Annex A, Eq. 1 coefficients: log10 L(j) = N(x)/D(x) with x = ln j.
constexpr double a = -1.3011877, b = -2.5840191e-2, c = 8.0242636e-2, d = -1.0320229e-1,
                 e = 1.3646699e-1, f = 2.8745620e-2, g = -2.5468404e-2, h = -3.1978977e-3,
                 k = 1.2992634e-4, m = 1.3635334e-3;

// PS3.14 Annex A, Eq. 2 coefficients: j(L) = Σ c_i (log10 L)^i.
constexpr double kEq2[] = {71.498068,   94.593053,  41.912053,   9.8247004,   0.28175407,
                           -1.1878455, -0.18014349, 0.14710899, -0.017046845};

constexpr double kLn10 = 2.302585092994045684;

struct Eq1 {
    double log10L;      // N/D
    double dLog10L_dx;  // derivative with respect to x = ln j
};

Eq1 eq1(double x) {
    const double N = a + x * (c + x * (e + x * (g + x * m)));
    const double dN = c + x * (2 * e + x * (3 * g + x * 4 * m));
    const double D = 1 + x * (b + x * (d + x * (f + x * (h + x * k))));
    const double dD = b + x * (2 * d + x * (3 * f + x * (4 * h + x * 5 * k)));
    return {N / D, (dN * D - N * dD) / (D * D)};
}

// Eq. 1 at j = 1 (x = 0): log10 L = a, d(log10 L)/dj = c − a·b.
const double kL1 = std::pow(10.0, a);                       // 0.04997 cd/m²
const double kDLdj1 = kL1 * kLn10 * (c - a * b);            // dL/dj at j = 1, cd/m² per JND
const double kRoseC = kDLdj1 / std::sqrt(kL1);              // ΔL = c·√L (de Vries–Rose)
const double kJZero = 1.0 - 2.0 * std::sqrt(kL1) / kRoseC;  // j(0) ≈ −17.6

// Eq. 1 is continued above j = 1023 up to 1e5 cd/m², where its denominator is still far from its
// pole (near j ≈ 5000); above that, Weber's law (constant ΔL/L, log-linear j) with the slope of Eq. 1
// at the crossover keeps the index finite for every finite luminance.
constexpr double kLog10LWeber = 5.0;

double eq1InverseX(double log10L);  // forward-declared for kWeber

struct Weber {
    double x;          // ln j at the crossover
    double j;          // j at the crossover
    double slope;      // d(log10 L)/dj there
};
const Weber kWeber = [] {
    const double x = eq1InverseX(kLog10LWeber);
    const double j = std::exp(x);
    return Weber{x, j, eq1(x).dLog10L_dx / j};
}();

// Solves N(x)/D(x) = log10L for x in [0, x_weber] by safeguarded Newton, started from Eq. 2.
double eq1InverseX(double log10L) {
    double lo = 0.0, hi = std::log(5000.0);  // bracket: Eq. 1 is increasing on it
    double jStart = 0.0;
    {
        double p = 0.0;
        for (int i = 8; i >= 0; --i) p = p * log10L + kEq2[i];
        jStart = std::clamp(p, 1.0, 4000.0);
    }
    double x = std::log(jStart);
    for (int it = 0; it < 60; ++it) {
        const Eq1 v = eq1(x);
        const double r = v.log10L - log10L;
        if (r > 0) hi = std::min(hi, x); else lo = std::max(lo, x);
        double next = x - r / v.dLog10L_dx;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - x) < 1e-15 * std::max(1.0, std::abs(x))) return next;
        x = next;
    }
    return x;
}

}  // namespace

Luminance gsdfLuminance(JndIndex jnd) {
    const double j = jnd.value;
    if (std::isnan(j)) return {0.0};
    if (j < 1.0) {
        if (j <= kJZero) return {0.0};
        const double s = std::sqrt(kL1) - (1.0 - j) * kRoseC / 2.0;
        return {s * s};
    }
    if (j <= kWeber.j) return {std::pow(10.0, eq1(std::log(j)).log10L)};
    const double log10L = kLog10LWeber + (j - kWeber.j) * kWeber.slope;
    return {std::pow(10.0, std::min(log10L, 308.0))};
}

JndIndex gsdfIndex(Luminance lum) {
    double L = lum.cd_m2;
    if (!(L > 0.0)) return {kJZero};  // 0, negative, NaN
    if (std::isinf(L)) L = std::numeric_limits<double>::max();
    if (L < kL1) return {1.0 - 2.0 * (std::sqrt(kL1) - std::sqrt(L)) / kRoseC};
    const double log10L = std::log10(L);
    if (log10L >= kLog10LWeber) return {kWeber.j + (log10L - kLog10LWeber) / kWeber.slope};
    return {std::exp(eq1InverseX(log10L))};
}

JndIndex gsdfIndexAtZero() { return {kJZero}; }

GsdfRegion gsdfRegion(Luminance L) {
    // The standard's end points are j = 1 and j = 1023, i.e. Eq. 1 evaluated there.
    static const double lo = kL1;
    static const double hi = gsdfLuminance({kGsdfIndexMax}).cd_m2;
    if (!(L.cd_m2 >= lo)) return GsdfRegion::Below;
    if (L.cd_m2 > hi * (1 + 1e-12)) return GsdfRegion::Above;
    return GsdfRegion::Standard;
}

double gsdfIndexEq2(Luminance L) {
    const double x = std::log10(L.cd_m2);
    double p = 0.0;
    for (int i = 8; i >= 0; --i) p = p * x + kEq2[i];
    return p;
}

JndTable::JndTable() {
    step_ = (kLogMax - kLogMin) / (kSamples - 1);
    jnd_.resize(kSamples);
    slope_.resize(kSamples);
    jAtZero_ = gsdfIndexAtZero().value;
    for (int i = 0; i < kSamples; ++i) {
        const double u = kLogMin + i * step_;
        const double L = std::pow(10.0, u);
        jnd_[i] = gsdfIndex({L}).value;
        // Analytic dj/du of each branch (u = log10 L).
        double dj_du = 0.0;
        if (L < kL1) {
            dj_du = std::sqrt(L) * kLn10 / kRoseC;  // d/du of 2√L/c
        } else if (u >= kLog10LWeber) {
            dj_du = 1.0 / kWeber.slope;
        } else {
            const double j = jnd_[i];
            dj_du = j / eq1(std::log(j)).dLog10L_dx;
        }
        slope_[i] = dj_du;
    }
    jMin_ = jnd_.front();
    jMax_ = jnd_.back();
}

double JndTable::index(double L) const {
    if (!(L > 0.0)) return jAtZero_;
    const double u = std::log10(L);
    const double t = (u - kLogMin) / step_;
    if (!(t >= 0.0) || !(t < kSamples - 1)) return gsdfIndex({L}).value;
    const int i = static_cast<int>(t);
    const double s = t - i;
    // Cubic Hermite on [u_i, u_i+1].
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
                 h11 = s3 - s2;
    return h00 * jnd_[i] + h10 * step_ * slope_[i] + h01 * jnd_[i + 1] + h11 * step_ * slope_[i + 1];
}

double JndTable::luminance(double j) const { return gsdfLuminance({j}).cd_m2; }

const JndTable& jndTable() {
    static const JndTable table;
    return table;
}

}  // namespace hdrvr
