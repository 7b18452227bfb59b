#include "hdr/calibration_json.h"

#include "hdr/error.h"
#include "hdr/gsdf.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

namespace hdrvr {
namespace {
using nlohmann::json;

// JSON has no Inf/NaN; a ratio with a zero black is reported as null.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json reportJson(const ConformanceReport& r) {
    json steps = json::array();
    for (const auto& s : r.steps)
        steps.push_back({{"level_low", s.levelLow},
                         {"level_high", s.levelHigh},
                         {"jnd_low", s.jndLow},
                         {"jnd_high", s.jndHigh},
                         {"cd_m2_low", s.low.cd_m2},
                         {"cd_m2_high", s.high.cd_m2},
                         {"contrast_per_jnd", s.measured},
                         {"gsdf_contrast_per_jnd", s.expected},
                         {"deviation_percent", s.deviationPercent},
                         {"pass", s.pass}});
    return {{"pass", r.pass},
            {"class", toString(r.displayClass)},
            {"max_deviation_percent", r.maxDeviationPercent},
            {"tolerance_percent", r.tolerancePercent},
            {"failing_steps", r.failingSteps},
            {"contrast_response_pass", r.contrastPass},
            {"luminance_ratio", num(r.luminanceRatio)},
            {"luminance_ratio_required", r.requiredRatio},
            {"luminance_ratio_pass", r.luminanceRatioPass},
            {"black_cd_m2", r.black.cd_m2},
            {"peak_cd_m2", r.peak.cd_m2},
            {"ambient_cd_m2", r.ambient.cd_m2},
            {"l_min_cd_m2", r.minAtEye.cd_m2},
            {"l_max_cd_m2", r.maxAtEye.cd_m2},
            {"ambient_to_black", num(r.ambientToBlack)},
            {"ambient_pass", r.ambientPass},
            {"ambient_tg18_ok", r.ambientTg18Ok},
            {"jnd_min", r.jndMin},
            {"jnd_max", r.jndMax},
            {"jnd_steps", r.jndSteps},
            {"steps", steps}};
}

json rules() {
    return {{"contrast_response", "AAPM TG18 luminance response: dL/L per JND within ±10 % (primary) / ±20 % (secondary) of the GSDF"},
            {"luminance_ratio", "AAPM TG18: L'max/L'min >= 250 (primary) / 100 (secondary), ambient included"},
            {"ambient", "AAPM TG270: L_amb <= L_min/1.5 (decides pass); TG18's L_amb < L_min/4 reported as ambient_tg18_ok"}};
}
}  // namespace

std::string conformanceReportToJson(const ConformanceReport& measured, const ConformanceReport* predicted) {
    json j = reportJson(measured);
    j["rules"] = rules();
    if (predicted) j["calibrated_prediction"] = reportJson(*predicted);
    return j.dump(2) + "\n";
}

namespace {
json pqJson(const PqTrackingReport& r) {
    json pts = json::array();
    for (const auto& p : r.points)
        pts.push_back({{"code", p.code},
                       {"signal", p.signal},
                       {"target_cd_m2", p.target.cd_m2},
                       {"measured_cd_m2", p.measured.cd_m2},
                       {"error_percent", p.errorPercent},
                       {"error_jnd", p.errorJnd},
                       {"clipped", p.clipped}});
    const double lmin = r.black.cd_m2 + r.ambient.cd_m2, lmax = r.peak.cd_m2 + r.ambient.cd_m2;
    return {{"pass", r.pass},
            {"luminance_ratio", num(lmax / lmin)},
            {"jnd_steps", int(std::floor(gsdfIndex({lmax}).value - gsdfIndex({lmin}).value))},
            {"tolerance_jnd", kPqTrackingToleranceJnd},
            {"max_error_jnd", r.maxAbsErrorJnd},
            {"mean_error_jnd", r.meanAbsErrorJnd},
            {"max_error_percent", r.maxAbsErrorPercent},
            {"clipped", r.clippedCount},
            {"bits", r.bits},
            {"range", r.narrowRange ? "narrow" : "full"},
            {"black_cd_m2", r.black.cd_m2},
            {"peak_cd_m2", r.peak.cd_m2},
            {"ambient_cd_m2", r.ambient.cd_m2},
            {"points", pts}};
}
}  // namespace

std::string pqTrackingReportToJson(const PqTrackingReport& measured, const PqTrackingReport* corrected) {
    json j = pqJson(measured);
    j["rule"] = "hdrvr: every code the display can show within 2 JND (at the eye) of SMPTE ST 2084; codes whose "
                "target is outside the display's black..peak are counted as clipped";
    if (corrected) j["corrected_prediction"] = pqJson(*corrected);
    return j.dump(2) + "\n";
}

std::string sessionRecordToJson(const SessionRecord& r) {
    json readings = json::array();
    for (const auto& x : r.readings) readings.push_back({x.ddl, x.emitted.cd_m2});
    json result = json::object();
    bool pass = true;
    if (r.result) {
        pass = pass && r.result->pass;
        result["gsdf"] = {{"pass", r.result->pass},
                          {"class", toString(r.result->displayClass)},
                          {"max_deviation_percent", r.result->maxDeviationPercent},
                          {"failing_steps", r.result->failingSteps},
                          {"luminance_ratio", num(r.result->luminanceRatio)},
                          {"ambient_to_black", num(r.result->ambientToBlack)},
                          {"jnd_steps", r.result->jndSteps}};
        if (r.predictedMaxDeviationPercent)
            result["gsdf"]["predicted_max_deviation_percent"] = *r.predictedMaxDeviationPercent;
    }
    if (r.pqTracking) {
        pass = pass && r.pqTracking->pass;
        result["pq"] = {{"pass", r.pqTracking->pass},
                        {"max_error_jnd", r.pqTracking->maxAbsErrorJnd},
                        {"mean_error_jnd", r.pqTracking->meanAbsErrorJnd},
                        {"clipped", r.pqTracking->clippedCount}};
    }
    if (r.psf)
        result["psf"] = {{"sigma", r.psf->sigma}, {"rms_residual", r.psf->rmsResidual}, {"peak_cd_m2", r.psf->peak_cd_m2}};
    result["pass"] = pass;
    json j = {{"date", r.date},
              {"display", r.displayName},
              {"serial", r.serial ? json(*r.serial) : json(nullptr)},
              {"measurements", r.measurements},
              {"ambient_cd_m2", r.ambient.cd_m2},
              {"readings", readings},
              {"result", result}};
    if (!r.profile.empty()) j["profile"] = r.profile;
    return j.dump();
}

void appendSessionRecord(const std::filesystem::path& history, const SessionRecord& record) {
    std::error_code ec;
    if (history.has_parent_path()) std::filesystem::create_directories(history.parent_path(), ec);
    std::ofstream out(history, std::ios::app | std::ios::binary);
    if (!out) throw Error("QA history " + history.string() + ": cannot be opened for appending");
    out << sessionRecordToJson(record) << "\n";
    out.flush();
    if (!out) throw Error("QA history " + history.string() + ": write failed");
}

}  // namespace hdrvr
