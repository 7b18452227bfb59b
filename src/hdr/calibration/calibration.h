#pragma once
// Display calibration to the DICOM GSDF (PS3.14 §6–7): from a characteristic curve and the ambient
// luminance, the lookup table that makes equal input steps equal JND steps; the TG18-LN style list of
// levels to measure; the calibrated display profile; and a session record for the site's QA history.
// Everything a GUI needs to drive an interactive session lives here (CalibrationSession); the CLI
// (`hdrvr calibrate`) and the viewer call the same functions.
#include "hdr/calibration/backlight_psf_fit.h"
#include "hdr/display/characteristic_curve.h"
#include "hdr/calibration/conformance.h"
#include "hdr/display/display_profile.h"
#include "hdr/display/measurements.h"
#include "hdr/calibration/pq_calibration.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

// Input level (0 … 2^inputBits − 1) → DDL, PS3.14 §7: input level p targets the JND index
//   j(p) = J(L'min) + p/(2^n − 1) · (J(L'max) − J(L'min)),   L'min = L(0) + L_amb, L'max = L(max) + L_amb,
// and its DDL is the one whose luminance at the eye, L(DDL) + L_amb, is nearest to gsdfLuminance(j(p)).
struct GsdfLut {
    int inputBits = 8;
    int maxDdl = 255;
    Luminance ambient;
    double jndMin = 0, jndMax = 0;  // J(L'min), J(L'max): hdrvr's exact inverse of PS3.14 Eq. 1
    std::vector<int> ddl;           // 2^inputBits entries, non-decreasing, 0 … maxDdl
    std::vector<double> target_cd_m2;  // luminance at the eye each input level aims at
};

// Throws InputError when inputBits is not 8, 10 or 12 (or, for other callers, not in 1..16) or the
// ambient is negative or not finite.
GsdfLut gsdfCalibrationLut(const CharacteristicCurve& curve, Luminance ambient, int inputBits);

// The levels of a TG18-LN style luminance-response measurement: `count` DDLs (18 in TG18-LN) evenly
// spread over 0 … maxDdl, rounded, first 0, last maxDdl. For 8 bit: 0, 15, 30, … 255.
std::vector<int> tg18LuminanceLevels(int maxDdl, int count = 18);

// A TG18-LN style test pattern of DDLs (row-major, width·height): a uniform surround at 20 % of the
// maximum DDL and a centred square measurement patch at `ddl` covering 10 % of the area (AAPM TG18's
// TG18-LN patterns: the surround keeps the display's and the eye's adaptation constant
// while the photometer reads the patch). Throws InputError when the size is below 16×16 or ddl is not
// in 0..maxDdl.
std::vector<std::uint16_t> tg18LnPattern(int width, int height, int ddl, int maxDdl);

// The calibrated display's predicted response at the TG18 levels of its *input*: input level p shows
// curve.at(lut.ddl[p]). Feeds assessConformance to predict what a re-measurement will show (the
// residual is the DDL quantization).
std::vector<CurvePoint> predictedCalibratedLevels(const CharacteristicCurve& curve, const GsdfLut& lut, int count = 18);

// The profile of the measured display with its calibration: panel response `table` = the readings,
// black/peak = the readings at DDL 0 and max, ambient as measured, panel.bits from maxDdl (maxDdl + 1
// must be a power of two), and the LUT with its metadata. Throws InputError when maxDdl + 1 is not a
// power of two.
struct CalibrationMetadata {
    std::string date;          // ISO 8601 UTC
    std::string measurements;  // source file name (no folders)
    DisplayClass displayClass = DisplayClass::Primary;
    double maxDeviationPercent = 0;  // of the readings (before calibration)
    double predictedMaxDeviationPercent = 0;  // through the LUT (after calibration)
};
DisplayProfile calibratedProfile(const std::string& name, const std::string& description, const CharacteristicCurve& curve,
                                 const GsdfLut& lut, const CalibrationMetadata& meta);

// What a GSDF calibration of a measured display comes to: the LUT, the conformance of the readings
// as measured (curve.points() over 0 … maxDdl) and the predicted conformance through the LUT (the
// TG18 levels of its input). `hdrvr calibrate` and the viewer's session both judge through this.
// Throws InputError as gsdfCalibrationLut does.
struct GsdfAssessment {
    GsdfLut lut;
    ConformanceReport measured;
    ConformanceReport predicted;
};
GsdfAssessment assessGsdfCalibration(const CharacteristicCurve& curve, Luminance ambient, DisplayClass displayClass,
                                     int inputBits);

// A dual-modulation display's measured profile: `base` (its backlight geometry, primaries …) with the
// fitted PSF (backlight.psf: sigma and the radial profile, r = i·radialStep) and, when given, the panel
// readings taken at full backlight: panel response `table`, peak = the reading at the maximum DDL,
// panel.contrast = peak / the reading at DDL 0. Throws InputError when base is not dual-modulation or
// the result does not validate.
DisplayProfile dualModulationCalibratedProfile(const DisplayProfile& base, const std::string& name,
                                               const BacklightPsfFit& psf, const CharacteristicCurve* panelAtFullBacklight);

// One session, as kept in a QA history: who, when, what was read, and what came of it.
struct SessionRecord {
    std::string date;  // ISO 8601 UTC
    std::string displayName;
    std::optional<std::string> serial;
    std::string measurements;  // source, when read from a file
    Luminance ambient;
    std::vector<Reading> readings;
    std::optional<ConformanceReport> result;  // GSDF conformance of the readings
    std::optional<double> predictedMaxDeviationPercent;
    std::optional<PqTrackingReport> pqTracking;  // PQ monitors: tracking of ST 2084
    std::optional<BacklightPsfFit> psf;          // dual modulation: the fitted backlight PSF
    std::string profile;       // where the calibrated profile was written (empty if none)
    std::optional<DisplayClass> displayClass;  // the class the session judged against
    std::string software;      // what ran the session, e.g. "hdrvr-viewer 0.9.0" (empty if not known)
};

// An interactive calibration session's state. The GUI shows patternDdls() one at a time (uniform
// patch on a surround, TG18-LN style), types each reading into record(), and redraws the chart from
// conformance() as readings come in; finish() builds the LUT and profile once complete().
class CalibrationSession {
public:
    // Throws InputError on maxDdl < 1, fewer than 2 levels or a negative ambient.
    CalibrationSession(std::string displayName, std::optional<std::string> serial, int maxDdl, Luminance ambient,
                       DisplayClass displayClass, int levels = 18);

    const std::vector<int>& patternDdls() const { return pattern_; }
    // The next DDL without a reading, or nullopt when all are measured.
    std::optional<int> nextDdl() const;
    // Record (or replace) the reading at a pattern DDL. Throws InputError when the DDL is not one of
    // patternDdls() or the luminance is negative or not finite.
    void record(int ddl, Luminance emitted);
    bool complete() const;
    // Conformance of the readings so far (those at 0 … the highest DDL read, scaled to that range);
    // nullopt with fewer than two readings including DDL 0.
    std::optional<ConformanceReport> conformance() const;
    // Readings in DDL order.
    MeasurementSet measurements() const;

    const std::string& displayName() const { return name_; }
    // Readings that break the strict increase of luminance with DDL (PS3.14 §7 needs a monotone
    // characteristic curve): each names the pattern DDL whose reading does not exceed the one read
    // at the previous measured level, with both values. Empty when the readings so far increase.
    struct Issue {
        int ddl = 0;
        std::string message;
    };
    std::vector<Issue> issues() const;
    // How many more readings conformance() needs before it can judge anything (DDL 0 and one more
    // level): 0, 1 or 2. With issues() it stays nullopt until they are corrected.
    int readingsBeforeConformance() const;
    // The pattern DDLs still without a reading.
    std::vector<int> unmeasuredDdls() const;

    // The calibration of a complete session (PS3.14 LUT with `inputBits` 8, 10 or 12 input bits), the
    // calibrated profile named `profileName`, and its session record (date, display, serial, class,
    // ambient, readings, result; `profile` and `software` left for the caller, who knows where the
    // profile goes). Throws InputError naming the unmeasured DDLs when not complete(), and as
    // CharacteristicCurve and calibratedProfile do.
    struct Outcome {
        GsdfAssessment assessment;
        DisplayProfile profile;
        SessionRecord record;
    };
    Outcome finish(int inputBits, const std::string& profileName, const std::string& date) const;

    const std::optional<std::string>& serial() const { return serial_; }
    Luminance ambient() const { return ambient_; }
    DisplayClass displayClass() const { return class_; }
    int maxDdl() const { return maxDdl_; }

private:
    std::string name_;
    std::optional<std::string> serial_;
    int maxDdl_;
    Luminance ambient_;
    DisplayClass class_;
    std::vector<int> pattern_;
    std::vector<std::optional<double>> readings_;  // per pattern DDL
};

// Current UTC time as ISO 8601 (YYYY-MM-DDThh:mm:ssZ).
std::string utcTimestamp();

}  // namespace hdrvr
