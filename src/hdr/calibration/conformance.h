#pragma once
// Conformance of a display's measured luminance response with the DICOM GSDF, in the terms of
// acceptance testing (AAPM TG18, Samei et al., Med. Phys. 32(4):1205, 2005, luminance-response
// test; ACR–AAPM–SIIM Technical Standard for Electronic Practice of Medical Imaging).
//
// Contrast response (TG18 luminance response): for neighbouring measured levels i, i+1 with
// luminance at the eye L'ᵢ (emitted + ambient) and the JND indices Jᵢ they ought to have — spread evenly between
// J(L'min) and J(L'max) in proportion to their input level, which is what a GSDF-calibrated display
// does —
//     δᵢ = 2 (L'ᵢ₊₁ − L'ᵢ) / ((L'ᵢ₊₁ + L'ᵢ) (Jᵢ₊₁ − Jᵢ))          (dL/L per JND)
// and the GSDF's own δ for the same J pair from gsdfLuminance. The deviation is (δmeas − δGSDF)/δGSDF;
// a display conforms when every step is within ±10 % (primary: diagnostic) or ±20 % (secondary:
// clinical review) — TG18's acceptance criteria, as the ACR–AAPM–SIIM standard repeats them.
//
// Luminance ratio L'max/L'min (ambient included): at least 250 for primary and 100 for secondary
// displays (TG18's acceptance criteria; the ACR–AAPM–SIIM standard's "at least 250").
//
// Ambient against black: the rule hdrvr uses is AAPM TG270 (Bevins et al., 2019): the reflected
// ambient luminance L_amb should not exceed L_min/1.5 (L_min: the display's own black, ambient
// excluded), so that ambient light does not eat the darkest JNDs. TG18's stricter advice
// (L_amb < L_min/4) is reported alongside as `ambient_tg18_ok` but does not decide `pass`.
// Section numbers are not cited: these rules were taken from the reports' summaries and have not been
// checked against the clause text.
#include "hdr/display/characteristic_curve.h"
#include "core/units.h"

#include <string>
#include <vector>

namespace hdrvr {

enum class DisplayClass { Primary, Secondary };
const char* toString(DisplayClass c);  // "primary", "secondary"
// "primary" or "secondary"; throws InputError listing both otherwise.
DisplayClass displayClassFromString(const std::string& s);
double contrastTolerance(DisplayClass c);         // 0.10 or 0.20 (fraction)
double requiredLuminanceRatio(DisplayClass c);    // 250 or 100

inline constexpr double kAmbientToBlackLimit = 1.0 / 1.5;  // TG270: L_amb <= L_min / 1.5
inline constexpr double kAmbientToBlackTg18 = 0.25;        // TG18: L_amb < L_min / 4

struct ContrastStep {
    double levelLow = 0, levelHigh = 0;  // input levels (DDL or calibrated input) of the pair
    double jndLow = 0, jndHigh = 0;      // the JND indices they ought to have
    Luminance low, high;                 // measured, at the eye (ambient included)
    double measured = 0;                 // δ, dL/L per JND
    double expected = 0;                 // the GSDF's δ for the same JNDs
    double deviationPercent = 0;         // 100·(measured − expected)/expected
    bool pass = true;
};

struct ConformanceReport {
    DisplayClass displayClass = DisplayClass::Primary;
    double tolerancePercent = 10;
    Luminance black, peak, ambient;      // emitted black and peak; reflected ambient
    Luminance minAtEye, maxAtEye;        // L'min, L'max
    double luminanceRatio = 0;           // L'max / L'min
    double requiredRatio = 250;
    bool luminanceRatioPass = false;
    double ambientToBlack = 0;           // L_amb / L_min
    bool ambientPass = false;            // TG270 rule (decides pass)
    bool ambientTg18Ok = false;          // TG18 rule (advisory)
    double jndMin = 0, jndMax = 0;
    int jndSteps = 0;                    // floor(J(L'max) − J(L'min))
    std::vector<ContrastStep> steps;
    double maxDeviationPercent = 0;      // largest |deviation|
    int failingSteps = 0;
    bool contrastPass = false;
    bool pass = false;                   // contrast, luminance ratio and ambient all pass
};

// `levels`: measured (input level, emitted cd/m²) pairs, increasing, the first at level 0 and the
// last at maxLevel (the readings of a display, or the predicted response through a calibration LUT).
// Throws InputError when there are fewer than 2 levels, they do not increase, or do not span
// 0..maxLevel.
ConformanceReport assessConformance(const std::vector<CurvePoint>& levels, double maxLevel, Luminance ambient,
                                    DisplayClass displayClass);

}  // namespace hdrvr
