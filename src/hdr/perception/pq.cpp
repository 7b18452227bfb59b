#include "hdr/perception/pq.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {

double pqEncode(Luminance L) {
    if (!(L.cd_m2 > 0)) return 0.0;  // also NaN
    const double y = std::min(L.cd_m2 / kPqPeakCdM2, 1.0);
    const double ym1 = std::pow(y, kPqM1);
    return std::pow((kPqC1 + kPqC2 * ym1) / (1.0 + kPqC3 * ym1), kPqM2);  // ST 2084 Eq. 5.1
}

Luminance pqDecode(double signal) {
    if (!(signal > 0)) return {0.0};  // also NaN
    const double e = std::pow(std::min(signal, 1.0), 1.0 / kPqM2);
    const double num = std::max(e - kPqC1, 0.0);
    const double den = kPqC2 - kPqC3 * e;  // > 0 for e <= 1: c2 − c3 = 0.164
    return {kPqPeakCdM2 * std::pow(num / den, 1.0 / kPqM1)};  // ST 2084 Eq. 4.1
}

namespace {
struct CodeRange {
    double lo, span;
};
CodeRange codeRange(int bits, bool narrow) {
    const double scale = std::ldexp(1.0, bits - 8);
    if (narrow) return {16.0 * scale, 219.0 * scale};  // BT.2100 Table 9 (narrow range)
    return {0.0, std::ldexp(1.0, bits) - 1.0};
}
}  // namespace

double pqSignalFromCode(double code, int bits, bool narrowRange) {
    const auto r = codeRange(bits, narrowRange);
    const double e = (code - r.lo) / r.span;
    if (!(e > 0)) return 0.0;
    return std::min(e, 1.0);
}

double pqCodeFromSignal(double signal, int bits, bool narrowRange) {
    const auto r = codeRange(bits, narrowRange);
    const double e = std::isnan(signal) ? 0.0 : std::clamp(signal, 0.0, 1.0);
    return std::round(r.lo + e * r.span);
}

}  // namespace hdrvr
