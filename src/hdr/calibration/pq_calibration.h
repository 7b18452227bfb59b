#pragma once
// PQ (SMPTE ST 2084) monitors: how closely measured luminance per code value tracks the ST 2084 EOTF,
// and the correction LUT (input code → code to send) that makes it track within the display's range.
//
// Readings are (code value, emitted cd/m²) pairs — a MeasurementSet whose `ddl` is the PQ code value
// (0 … 2^bits − 1). The target of code c is pqDecode(signal(c)); targets below the display's black or
// above its peak cannot be shown and are counted as clipped, not as errors (a 1000 cd/m² monitor
// cannot show 4000 cd/m² code values; ST 2084 leaves that to the display's tone mapping).
// Errors are stated in JND at the eye (ambient added to both), the perceived unit, and in %.
#include "hdr/display/characteristic_curve.h"
#include "hdr/display/display_profile.h"
#include "hdr/display/measurements.h"

#include <string>
#include <vector>

namespace hdrvr {

// hdrvr's own criterion (ST 2084 sets none for displays): a monitor tracks PQ when every code value
// it can show lands within 2 JND of its target — 10-bit PQ steps are about 0.5–1 JND apart over most
// of the range, so this allows quantization plus a JND of error.
inline constexpr double kPqTrackingToleranceJnd = 2.0;

struct PqTrackingPoint {
    int code = 0;
    double signal = 0;       // E', 0..1
    Luminance target;        // ST 2084 EOTF
    Luminance measured;      // emitted
    double errorPercent = 0; // 100·(measured − target)/target
    double errorJnd = 0;     // J(measured + amb) − J(target + amb)
    bool clipped = false;    // target outside the display's black … peak
};

struct PqTrackingReport {
    int bits = 10;
    bool narrowRange = false;
    Luminance black, peak, ambient;
    std::vector<PqTrackingPoint> points;
    int clippedCount = 0;
    double maxAbsErrorJnd = 0;      // over points not clipped
    double meanAbsErrorJnd = 0;
    double maxAbsErrorPercent = 0;
    bool pass = false;              // maxAbsErrorJnd <= kPqTrackingToleranceJnd
};

// Readings and, as clipped points, readings.clipped (MonotoneRule::AllowClippedTop). Throws InputError
// when bits is not 8..16 or a code value is beyond 2^bits − 1.
PqTrackingReport assessPqTracking(const MeasurementSet& readings, int bits, bool narrowRange, Luminance ambient);

// Input code → code to send, for every code (2^bits entries): the code whose measured luminance
// (curve: code → emitted cd/m²) is nearest to the ST 2084 target, clamped into black … peak.
std::vector<int> pqCorrectionLut(const CharacteristicCurve& curve, int bits, bool narrowRange);

// What the monitor will show through the correction LUT at the measured codes: code c shows
// curve.at(lut[c]). Same origin and codes as `readings`.
MeasurementSet pqCorrectedReadings(const MeasurementSet& readings, const CharacteristicCurve& curve, const std::vector<int>& lut);

// The PQ monitor's profile: kind pq, panel table = the readings, pq bits/range, and the correction
// LUT as calibration function "pq". Throws InputError as DisplayProfile does.
DisplayProfile pqCalibratedProfile(const std::string& name, const std::string& description, const CharacteristicCurve& curve,
                                   int bits, bool narrowRange, Luminance ambient, const std::vector<int>& lut,
                                   const std::string& date, const std::string& measurements);

}  // namespace hdrvr
