#include "hdr/calibration/pq_calibration.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/perception/pq.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {

PqTrackingReport assessPqTracking(const MeasurementSet& m, int bits, bool narrow, Luminance ambient) {
    if (bits < 8 || bits > 16) throw InputError("PQ tracking: bits " + std::to_string(bits) + " is not in 8..16");
    if (m.readings.size() < 2)
        throw InputError("PQ tracking " + m.origin + ": " + std::to_string(m.readings.size()) +
                         " readings; expected at least 2");
    const int maxCode = (1 << bits) - 1;
    PqTrackingReport r;
    r.bits = bits;
    r.narrowRange = narrow;
    r.ambient = ambient;
    r.black = m.readings.front().emitted;
    r.peak = m.readings.back().emitted;
    double sum = 0;
    int n = 0;
    std::vector<Reading> all = m.readings;
    all.insert(all.end(), m.clipped.begin(), m.clipped.end());
    for (const auto& x : all) {
        if (x.ddl > maxCode)
            throw InputError("PQ tracking " + m.origin + ", line " + std::to_string(x.line) + ": code " +
                             std::to_string(x.ddl) + " is beyond the " + std::to_string(bits) + "-bit maximum " +
                             std::to_string(maxCode));
        PqTrackingPoint p;
        p.code = x.ddl;
        p.signal = pqSignalFromCode(x.ddl, bits, narrow);
        p.target = pqDecode(p.signal);
        p.measured = x.emitted;
        // Half a percent of slack at the ends: a display at its own black or peak is not "tracking badly".
        p.clipped = p.target.cd_m2 < r.black.cd_m2 * 1.005 || p.target.cd_m2 > r.peak.cd_m2 * 0.995 || x.ddl > m.readings.back().ddl;
        p.errorPercent = p.target.cd_m2 > 0 ? 100.0 * (p.measured.cd_m2 - p.target.cd_m2) / p.target.cd_m2 : 0.0;
        p.errorJnd = gsdfIndex({p.measured.cd_m2 + ambient.cd_m2}).value - gsdfIndex({p.target.cd_m2 + ambient.cd_m2}).value;
        if (p.clipped) {
            ++r.clippedCount;
        } else {
            r.maxAbsErrorJnd = std::max(r.maxAbsErrorJnd, std::abs(p.errorJnd));
            r.maxAbsErrorPercent = std::max(r.maxAbsErrorPercent, std::abs(p.errorPercent));
            sum += std::abs(p.errorJnd);
            ++n;
        }
        r.points.push_back(p);
    }
    r.meanAbsErrorJnd = n ? sum / n : 0.0;
    r.pass = r.maxAbsErrorJnd <= kPqTrackingToleranceJnd;
    return r;
}

std::vector<int> pqCorrectionLut(const CharacteristicCurve& curve, int bits, bool narrow) {
    if (bits < 8 || bits > 16) throw InputError("PQ correction: bits " + std::to_string(bits) + " is not in 8..16");
    const int n = 1 << bits;
    std::vector<int> lut(n);
    for (int c = 0; c < n; ++c) {
        const double target = std::clamp(pqDecode(pqSignalFromCode(c, bits, narrow)).cd_m2, curve.black().cd_m2,
                                         curve.peak().cd_m2);
        lut[c] = std::min(curve.nearestDdl({target}), n - 1);
    }
    for (int c = 1; c < n; ++c) lut[c] = std::max(lut[c], lut[c - 1]);
    return lut;
}

MeasurementSet pqCorrectedReadings(const MeasurementSet& readings, const CharacteristicCurve& curve, const std::vector<int>& lut) {
    MeasurementSet out = readings;
    for (auto& r : out.readings) {
        const size_t c = std::min(size_t(std::max(r.ddl, 0)), lut.size() - 1);
        r.emitted = curve.at(lut[c]);
    }
    return out;
}

DisplayProfile pqCalibratedProfile(const std::string& name, const std::string& description, const CharacteristicCurve& curve,
                                   int bits, bool narrow, Luminance ambient, const std::vector<int>& lut,
                                   const std::string& date, const std::string& measurements) {
    DisplayProfileSpec s;
    s.name = name;
    s.description = description;
    s.kind = DisplayKind::Pq;
    s.black_cd_m2 = curve.black().cd_m2;
    s.peak_cd_m2 = curve.peak().cd_m2;
    s.ambient_cd_m2 = ambient.cd_m2;
    s.primaries = {{0.708, 0.292}, {0.170, 0.797}, {0.131, 0.046}, {0.3127, 0.3290}};  // BT.2020 (HDR10)
    s.panel.model = PanelResponse::Model::Table;
    s.panel.bits = bits;
    for (const auto& p : curve.points()) s.panel.table.emplace_back(p.ddl, p.cd_m2);
    s.pq.bits = bits;
    s.pq.narrow_range = narrow;
    CalibrationLut c;
    c.function = "pq";
    c.input_bits = bits;
    c.lut = lut;
    c.date = date;
    c.measurements = measurements;
    s.calibration = std::move(c);
    return DisplayProfile(std::move(s));
}

}  // namespace hdrvr
