#include "hdr/calibration/calibration.h"

#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "core/format_number.h"
#include "hdr/perception/gsdf.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>

namespace hdrvr {
namespace {
void checkAmbient(Luminance a, const std::string& who) {
    if (!(std::isfinite(a.cd_m2) && a.cd_m2 >= 0))
        throw InputError(who + ": ambient " + formatNumber(a.cd_m2) + " cd/m² is not a finite value >= 0 cd/m²");
}
}  // namespace

GsdfLut gsdfCalibrationLut(const CharacteristicCurve& curve, Luminance ambient, int inputBits) {
    if (inputBits < 1 || inputBits > 16)
        throw InputError("GSDF calibration: input bits " + std::to_string(inputBits) + " is not in 1..16 (8, 10 or 12)");
    checkAmbient(ambient, "GSDF calibration");
    GsdfLut lut;
    lut.inputBits = inputBits;
    lut.maxDdl = curve.maxDdl();
    lut.ambient = ambient;
    lut.jndMin = gsdfIndex({curve.black().cd_m2 + ambient.cd_m2}).value;
    lut.jndMax = gsdfIndex({curve.peak().cd_m2 + ambient.cd_m2}).value;
    const int n = 1 << inputBits;
    lut.ddl.resize(n);
    lut.target_cd_m2.resize(n);
    for (int p = 0; p < n; ++p) {
        const double j = lut.jndMin + (double(p) / (n - 1)) * (lut.jndMax - lut.jndMin);
        const double atEye = gsdfLuminance({j}).cd_m2;
        lut.target_cd_m2[p] = atEye;
        lut.ddl[p] = curve.nearestDdl({atEye - ambient.cd_m2});
    }
    // The end points are black and peak by construction; pin them against rounding in J → L → J.
    lut.ddl.front() = 0;
    lut.ddl.back() = curve.maxDdl();
    for (int p = 1; p < n; ++p) lut.ddl[p] = std::max(lut.ddl[p], lut.ddl[p - 1]);
    return lut;
}

std::vector<int> tg18LuminanceLevels(int maxDdl, int count) {
    if (maxDdl < 1 || count < 2)
        throw InputError("TG18 levels: " + std::to_string(count) + " levels over DDL 0.." + std::to_string(maxDdl) +
                         "; expected at least 2 levels and a maximum DDL >= 1");
    std::vector<int> out;
    for (int k = 0; k < count; ++k) {
        const int d = int(std::lround(double(k) * maxDdl / (count - 1)));
        if (out.empty() || d > out.back()) out.push_back(d);
    }
    return out;
}

std::vector<std::uint16_t> tg18LnPattern(int width, int height, int ddl, int maxDdl) {
    if (width < 16 || height < 16 || width > 16384 || height > 16384)
        throw InputError("TG18-LN pattern: size " + std::to_string(width) + "x" + std::to_string(height) +
                         " is not within 16x16..16384x16384 pixels");
    if (maxDdl < 1 || maxDdl > 65535 || ddl < 0 || ddl > maxDdl)
        throw InputError("TG18-LN pattern: DDL " + std::to_string(ddl) + " is not in 0.." + std::to_string(maxDdl));
    const auto surround = std::uint16_t(std::lround(0.2 * maxDdl));
    std::vector<std::uint16_t> px(size_t(width) * height, surround);
    const int side = int(std::lround(std::sqrt(0.1 * double(width) * height)));
    const int x0 = (width - side) / 2, y0 = (height - side) / 2;
    for (int y = std::max(0, y0); y < std::min(height, y0 + side); ++y)
        for (int x = std::max(0, x0); x < std::min(width, x0 + side); ++x) px[size_t(y) * width + x] = std::uint16_t(ddl);
    return px;
}

std::vector<CurvePoint> predictedCalibratedLevels(const CharacteristicCurve& curve, const GsdfLut& lut, int count) {
    const int maxInput = int(lut.ddl.size()) - 1;
    std::vector<CurvePoint> out;
    for (int p : tg18LuminanceLevels(maxInput, count)) out.push_back({double(p), curve.at(lut.ddl[p]).cd_m2});
    return out;
}

DisplayProfile calibratedProfile(const std::string& name, const std::string& description, const CharacteristicCurve& curve,
                                 const GsdfLut& lut, const CalibrationMetadata& meta) {
    const int bits = bitsOfMaxDdl(curve.maxDdl());
    if ((1 << bits) - 1 != curve.maxDdl())
        throw InputError("calibrated profile '" + name + "': maximum DDL " + std::to_string(curve.maxDdl()) +
                         " is not 2^n − 1; expected a panel of n bits (255, 1023, 4095 …)");
    DisplayProfileSpec s;
    s.name = name;
    s.description = description;
    s.kind = DisplayKind::Sdr;
    s.black_cd_m2 = curve.black().cd_m2;
    s.peak_cd_m2 = curve.peak().cd_m2;
    s.ambient_cd_m2 = lut.ambient.cd_m2;
    s.panel.model = PanelResponse::Model::Table;
    s.panel.bits = bits;
    for (const auto& p : curve.points()) s.panel.table.emplace_back(p.ddl, p.cd_m2);
    CalibrationLut c;
    c.function = "gsdf";
    c.input_bits = lut.inputBits;
    c.lut = lut.ddl;
    c.date = meta.date;
    c.measurements = meta.measurements;
    c.display_class = toString(meta.displayClass);
    c.max_deviation_percent = meta.maxDeviationPercent;
    c.predicted_max_deviation_percent = meta.predictedMaxDeviationPercent;
    s.calibration = std::move(c);
    return DisplayProfile(std::move(s));
}

GsdfAssessment assessGsdfCalibration(const CharacteristicCurve& curve, Luminance ambient, DisplayClass cls, int inputBits) {
    GsdfLut lut = gsdfCalibrationLut(curve, ambient, inputBits);
    ConformanceReport measured = assessConformance(curve.points(), curve.maxDdl(), ambient, cls);
    ConformanceReport predicted =
        assessConformance(predictedCalibratedLevels(curve, lut), double(lut.ddl.size() - 1), ambient, cls);
    return {std::move(lut), std::move(measured), std::move(predicted)};
}

DisplayProfile dualModulationCalibratedProfile(const DisplayProfile& base, const std::string& name,
                                               const BacklightPsfFit& psf, const CharacteristicCurve* panel) {
    if (!displayProcessor(base).factorizes() || !base.spec().backlight)
        throw InputError("display profile '" + base.name() + "' is " + toString(base.kind()) +
                         "; expected a dual-modulation profile to take the backlight geometry from");
    DisplayProfileSpec s = base.spec();
    s.name = name;
    s.description = "measured backlight PSF (sigma " + formatNumber(psf.sigma) + " spacings)" +
                    (panel ? " and panel response" : "") + "; from " + base.name();
    auto& b = *s.backlight;
    b.psf_sigma = psf.sigma;
    b.psf_radial = psf.radial;
    b.psf_radial_step = psf.radialStep;
    if (panel) {
        const int bits = bitsOfMaxDdl(panel->maxDdl());
        if ((1 << bits) - 1 != panel->maxDdl())
            throw InputError("dual-modulation profile '" + name + "': panel maximum DDL " +
                             std::to_string(panel->maxDdl()) + " is not 2^n − 1");
        s.panel.model = PanelResponse::Model::Table;
        s.panel.bits = bits;
        s.panel.table.clear();
        for (const auto& p : panel->points()) s.panel.table.emplace_back(p.ddl, p.cd_m2);
        s.peak_cd_m2 = panel->peak().cd_m2;
        if (panel->black().cd_m2 > 0) s.panel.contrast = panel->peak().cd_m2 / panel->black().cd_m2;
        s.black_cd_m2 = std::min(s.black_cd_m2, 0.5 * s.peak_cd_m2);
    }
    s.calibration.reset();
    return DisplayProfile(std::move(s));
}

CalibrationSession::CalibrationSession(std::string displayName, std::optional<std::string> serial, int maxDdl,
                                       Luminance ambient, DisplayClass displayClass, int levels)
    : name_(std::move(displayName)), serial_(std::move(serial)), maxDdl_(maxDdl), ambient_(ambient), class_(displayClass) {
    checkAmbient(ambient, "calibration session '" + name_ + "'");
    pattern_ = tg18LuminanceLevels(maxDdl, levels);
    readings_.assign(pattern_.size(), std::nullopt);
}

std::optional<int> CalibrationSession::nextDdl() const {
    for (size_t i = 0; i < pattern_.size(); ++i)
        if (!readings_[i]) return pattern_[i];
    return std::nullopt;
}

void CalibrationSession::record(int ddl, Luminance emitted) {
    const auto it = std::find(pattern_.begin(), pattern_.end(), ddl);
    if (it == pattern_.end()) {
        std::string valid;
        for (int d : pattern_) valid += (valid.empty() ? "" : ", ") + std::to_string(d);
        throw InputError("calibration session '" + name_ + "': DDL " + std::to_string(ddl) +
                         " is not a pattern level; expected one of: " + valid);
    }
    if (!(std::isfinite(emitted.cd_m2) && emitted.cd_m2 >= 0))
        throw InputError("calibration session '" + name_ + "': reading " + formatNumber(emitted.cd_m2) + " cd/m² at DDL " +
                         std::to_string(ddl) + " is not a finite luminance >= 0 cd/m²");
    readings_[size_t(it - pattern_.begin())] = emitted.cd_m2;
}

bool CalibrationSession::complete() const { return !nextDdl().has_value(); }

std::vector<int> CalibrationSession::unmeasuredDdls() const {
    std::vector<int> out;
    for (size_t i = 0; i < pattern_.size(); ++i)
        if (!readings_[i]) out.push_back(pattern_[i]);
    return out;
}

std::vector<CalibrationSession::Issue> CalibrationSession::issues() const {
    std::vector<Issue> out;
    std::optional<size_t> prev;
    for (size_t i = 0; i < pattern_.size(); ++i) {
        if (!readings_[i]) continue;
        if (prev && !(*readings_[i] > *readings_[*prev]))
            out.push_back({pattern_[i], "reading " + formatNumber(*readings_[i]) + " cd/m² at DDL " +
                                            std::to_string(pattern_[i]) + " does not exceed " +
                                            formatNumber(*readings_[*prev]) + " cd/m² at DDL " +
                                            std::to_string(pattern_[*prev]) +
                                            "; expected luminance to increase with DDL (check the reading or the photometer)"});
        prev = i;
    }
    return out;
}

int CalibrationSession::readingsBeforeConformance() const {
    const bool black = readings_.front().has_value();
    const bool other = std::any_of(readings_.begin() + 1, readings_.end(), [](const auto& r) { return r.has_value(); });
    return (black ? 0 : 1) + (other ? 0 : 1);
}

CalibrationSession::Outcome CalibrationSession::finish(int inputBits, const std::string& profileName,
                                                       const std::string& date) const {
    if (!complete()) {
        std::string missing;
        for (int d : unmeasuredDdls()) missing += (missing.empty() ? "" : ", ") + std::to_string(d);
        throw InputError("calibration session '" + name_ + "': no reading yet at DDL " + missing +
                         "; expected a reading at every one of the " + std::to_string(pattern_.size()) + " levels");
    }
    const CharacteristicCurve curve(measurements());
    GsdfAssessment a = assessGsdfCalibration(curve, ambient_, class_, inputBits);
    const CalibrationMetadata meta{date, "", class_, a.measured.maxDeviationPercent, a.predicted.maxDeviationPercent};
    DisplayProfile profile = calibratedProfile(
        profileName, "GSDF-calibrated in an interactive session on '" + name_ + "' (" + date + ")", curve, a.lut, meta);
    SessionRecord rec;
    rec.date = date;
    rec.displayName = name_;
    rec.serial = serial_;
    rec.ambient = ambient_;
    rec.readings = measurements().readings;
    rec.result = a.measured;
    rec.predictedMaxDeviationPercent = a.predicted.maxDeviationPercent;
    rec.displayClass = class_;
    return {std::move(a), std::move(profile), std::move(rec)};
}

MeasurementSet CalibrationSession::measurements() const {
    MeasurementSet m;
    m.origin = "session '" + name_ + "'";
    m.maxDdl = maxDdl_;
    m.ambient_cd_m2 = ambient_.cd_m2;
    for (size_t i = 0; i < pattern_.size(); ++i)
        if (readings_[i]) m.readings.push_back({pattern_[i], {*readings_[i]}, 0});
    return m;
}

std::optional<ConformanceReport> CalibrationSession::conformance() const {
    std::vector<CurvePoint> pts;
    for (size_t i = 0; i < pattern_.size(); ++i)
        if (readings_[i]) pts.push_back({double(pattern_[i]), *readings_[i]});
    if (pts.size() < 2 || pts.front().ddl != 0) return std::nullopt;
    for (size_t i = 1; i < pts.size(); ++i)
        if (!(pts[i].cd_m2 > pts[i - 1].cd_m2)) return std::nullopt;  // not monotone (yet): no chart
    // Partial sessions: the JND scale spans the levels read so far.
    return assessConformance(pts, pts.back().ddl, ambient_, class_);
}

std::string utcTimestamp() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

}  // namespace hdrvr
