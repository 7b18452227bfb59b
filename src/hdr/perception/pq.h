#pragma once
// SMPTE ST 2084 perceptual quantizer (PQ): the EOTF of HDR10 and ITU-R BT.2100 PQ.
//
// The signal E' (0..1, non-linear) maps to absolute display luminance 0..10000 cd/m²:
//   Y = ((max(E'^(1/m2) − c1, 0)) / (c2 − c3·E'^(1/m2)))^(1/m1),  L = 10000 cd/m² · Y   (ST 2084 Eq. 4.1)
// and its inverse
//   E' = ((c1 + c2·Y^m1) / (1 + c3·Y^m1))^m2                                               (ST 2084 Eq. 5.1)
// with the constants written the way the standard derives them (STYLE.md §2).
#include "core/units.h"

namespace hdrvr {

// ST 2084 §5 constants, exactly as the standard derives them.
inline constexpr double kPqM1 = 2610.0 / 16384.0;         // 0.1593017578125
inline constexpr double kPqM2 = 2523.0 / 4096.0 * 128.0;  // 78.84375
inline constexpr double kPqC1 = 3424.0 / 4096.0;          // 0.8359375 = c3 − c2 + 1
inline constexpr double kPqC2 = 2413.0 / 4096.0 * 32.0;   // 18.8515625
inline constexpr double kPqC3 = 2392.0 / 4096.0 * 32.0;   // 18.6875
inline constexpr double kPqPeakCdM2 = 10000.0;            // L at E' = 1

// Inverse EOTF: absolute luminance → PQ signal E' in [0, 1]. Luminance below 0 (or NaN) gives 0,
// above 10000 cd/m² gives 1 (the signal cannot say more); never throws.
double pqEncode(Luminance L);

// EOTF: PQ signal E' → absolute luminance in cd/m² (0..10000). E' is clamped to [0, 1] (NaN → 0);
// never throws.
Luminance pqDecode(double signal);

// Code values of a PQ signal with `bits` bits (8..16). Full range: E' = code / (2^bits − 1). Narrow
// (BT.2100 Table 9): E' = (code − 16·2^(bits−8)) / (219·2^(bits−8)), so 64..940 for 10 bit.
// Code → signal is clamped to [0, 1]; signal → code is rounded and clamped to the range's limits.
double pqSignalFromCode(double code, int bits, bool narrowRange);
double pqCodeFromSignal(double signal, int bits, bool narrowRange);

}  // namespace hdrvr
