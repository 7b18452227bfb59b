#include "hdr/io/calibration_json.h"

#include "core/error.h"
#include "hdr/perception/gsdf.h"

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
              {"class", r.displayClass ? json(toString(*r.displayClass)) : json(nullptr)},
              {"measurements", r.measurements},
              {"ambient_cd_m2", r.ambient.cd_m2},
              {"readings", readings},
              {"result", result}};
    if (!r.profile.empty()) j["profile"] = r.profile;
    if (!r.software.empty()) j["software"] = r.software;
    return j.dump();
}

void appendSessionRecord(const std::filesystem::path& history, const SessionRecord& record) {
    std::error_code ec;
    if (history.has_parent_path()) std::filesystem::create_directories(history.parent_path(), ec);
    std::ofstream out(history, std::ios::app | std::ios::binary);
    if (!out) throw OutputError("QA history " + history.string() + ": cannot be opened for appending");
    out << sessionRecordToJson(record) << "\n";
    out.flush();
    if (!out) throw OutputError("QA history " + history.string() + ": write failed");
}

SessionHistory readSessionHistory(const std::filesystem::path& history) {
    SessionHistory h;
    std::error_code ec;
    if (!std::filesystem::exists(history, ec)) return h;
    std::ifstream in(history, std::ios::binary);
    if (!in) throw Error("QA history " + history.string() + ": cannot be read");
    int lineNo = 0;
    for (std::string line; std::getline(in, line);) {
        ++lineNo;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const auto problem = [&](const std::string& what) {
            h.problems.push_back("QA history " + history.string() + ", line " + std::to_string(lineNo) + ": " + what);
        };
        const json j = json::parse(line, nullptr, false);
        if (j.is_discarded() || !j.is_object()) {
            problem("not a JSON object; expected one session record per line");
            continue;
        }
        if (!j.contains("date") || !j["date"].is_string() || !j.contains("display") || !j["display"].is_string()) {
            problem("no \"date\" and \"display\" strings; expected a session record");
            continue;
        }
        SessionHistoryEntry e;
        e.line = lineNo;
        e.date = j["date"];
        e.displayName = j["display"];
        if (j.contains("serial") && j["serial"].is_string()) e.serial = j["serial"].get<std::string>();
        if (j.contains("class") && j["class"].is_string()) e.displayClass = j["class"];
        if (j.contains("profile") && j["profile"].is_string()) e.profile = j["profile"];
        if (j.contains("software") && j["software"].is_string()) e.software = j["software"];
        if (j.contains("result") && j["result"].is_object()) {
            const json& r = j["result"];
            if (r.contains("pass") && r["pass"].is_boolean()) e.pass = r["pass"].get<bool>();
            if (r.contains("gsdf") && r["gsdf"].is_object() && r["gsdf"].contains("max_deviation_percent") &&
                r["gsdf"]["max_deviation_percent"].is_number())
                e.maxDeviationPercent = r["gsdf"]["max_deviation_percent"].get<double>();
            if (e.displayClass.empty() && r.contains("gsdf") && r["gsdf"].is_object() && r["gsdf"].contains("class") &&
                r["gsdf"]["class"].is_string())
                e.displayClass = r["gsdf"]["class"];
        }
        if (j.contains("readings") && j["readings"].is_array())
            for (const auto& x : j["readings"])
                if (x.is_array() && x.size() == 2 && x[0].is_number_integer() && x[1].is_number())
                    e.readings.push_back({x[0].get<int>(), {x[1].get<double>()}, 0});
        h.entries.push_back(std::move(e));
    }
    return h;
}

}  // namespace hdrvr
