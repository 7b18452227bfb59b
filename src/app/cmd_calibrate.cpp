// hdrvr calibrate --measurements FILE [--ambient L] [--class primary|secondary] --out DIR
//                 [--bits 8|10|12] [--name NAME] [--serial S] [--description D] [--history FILE] [--json]
//                 [--pq [--pq-range full|narrow]]
//                 [--dual-modulation BASE --psf-capture LED.exr --led-spacing PX]
//
// GSDF (default): reads photometer readings (CSV `ddl,cd_m2` or a DCMTK .lut), builds the GSDF
// calibration LUT (PS3.14), judges conformance (AAPM TG18) before and — predicted — after
// calibration, and writes
//   DIR/profile.json   the calibrated display profile (panel table + calibration LUT)
//   DIR/report.json    pass, max_deviation_percent, luminance_ratio, jnd_steps, every step, the rules
//   DIR/response.png   measured vs GSDF target (log luminance vs input level)
//   DIR/deviation.png  contrast-response deviation per JND step with the class tolerance
//   DIR/session.json   this session's record
// and appends the record to the QA history (DIR/qa_history.jsonl or --history FILE).
// --pq: the readings are PQ code values of an HDR10 monitor; report.json is the ST 2084 tracking
//   (pass, max_error_jnd, …), the profile carries the correction LUT, the plot is DIR/pq_tracking.png.
// --dual-modulation BASE: fits the backlight PSF from a capture of one lit LED (EXR, cd/m²) and takes
//   the readings as the panel at full backlight; the profile is BASE with the measured PSF and panel.
// Exit codes: 0 done (whether or not the display conforms: see `pass`), 2 usage, 3 bad input,
// 4 cannot write the output.
#include "app/cli.h"
#include "app/progress_line.h"
#include "hdr/calibration/backlight_psf_fit.h"
#include "hdr/calibration/calibration.h"
#include "hdr/io/calibration_json.h"
#include "hdr/calibration/conformance_plot.h"
#include "hdr/io/image_io.h"
#include "core/output_set.h"
#include "hdr/calibration/pq_calibration.h"
#include "core/error.h"

#include <fstream>
#include <iomanip>
#include <iostream>

namespace hdrvr::cli {

namespace {
namespace fs = std::filesystem;

struct CalibrateOptions {
    std::string measurements, displayClass = "primary", out, name, serial, description, history;
    std::optional<double> ambient;
    int bits = 8;
    bool json = false, overwrite = false;
    bool pq = false;
    std::string pqRange = "full";
    std::string dualModulation, psfCapture;
    std::optional<double> ledSpacing;
};

void writePlot(const fs::path& file, const LinePlot& p) { writePng8(file, p.width(), p.height(), 3, p.render()); }

struct Outputs {
    fs::path dir, history;
    std::vector<std::string> files;
    bool overwrite = false;
};

// Writes what every mode writes (profile, report, plots, session record, history line). Throws
// OutputError naming the file that cannot be written.
void writeOutputs(Outputs& o, const DisplayProfile& profile, const std::string& reportJson,
                  const std::vector<std::pair<std::string, LinePlot>>& plots, SessionRecord& rec) {
    OutputSet set(o.dir, "calibrate", o.overwrite);
    const fs::path stage = set.staging();
    // A history inside the output folder (the default one is) moves into the new set with its
    // earlier sessions, at the same place.
    const fs::path inSet = fs::absolute(o.history).lexically_normal().lexically_relative(fs::absolute(o.dir).lexically_normal());
    const bool historyInSet = !inSet.empty() && *inSet.begin() != "..";
    const fs::path history = historyInSet ? stage / inSet : o.history;
    std::error_code ec;
    if (historyInSet) {
        if (fs::create_directories(history.parent_path(), ec); ec)
            throw OutputError("cannot create folder " + history.parent_path().string() + ": " + ec.message());
        if (fs::exists(o.history, ec) && (fs::copy_file(o.history, history, ec), ec))
            throw OutputError("cannot copy QA history " + o.history.string() + " into the new set: " + ec.message());
    }
    rec.profile = (o.dir / "profile.json").string();
    writeFileAtomically(stage / "profile.json", displayProfileToJson(profile));
    writeFileAtomically(stage / "report.json", reportJson);
    o.files = {(o.dir / "profile.json").string(), (o.dir / "report.json").string()};
    for (const auto& [name, plot] : plots) {
        writePlot(stage / name, plot);
        o.files.push_back((o.dir / name).string());
    }
    writeFileAtomically(stage / "session.json", nlohmann::json::parse(sessionRecordToJson(rec)).dump(2) + "\n");
    o.files.push_back((o.dir / "session.json").string());
    if (historyInSet) appendSessionRecord(history, rec);
    set.commit(app::cliProgress());
    // A history elsewhere records the session once its outputs are in place.
    if (!historyInSet) appendSessionRecord(history, rec);
}

int runCalibrate(const CalibrateOptions& o) {
    // PQ monitors clip the codes above their peak: a plateau there is expected, not an error.
    const MeasurementSet m = readMeasurements(o.measurements, o.pq ? MonotoneRule::AllowClippedTop : MonotoneRule::Strict);
    const std::optional<double> ambient = o.ambient ? o.ambient : m.ambient_cd_m2;
    if (!ambient) {
        throw UsageError("calibrate: no ambient luminance: give --ambient L (cd/m²; 0 for a dark room) — " +
                         o.measurements + " has no `amb` line");
    }
    if (!o.dualModulation.empty() && (o.psfCapture.empty() || !o.ledSpacing)) {
        throw UsageError("calibrate: --dual-modulation needs --psf-capture LED.exr and --led-spacing PX");
    }
    if (o.pq && !o.dualModulation.empty()) {
        throw UsageError("calibrate: --pq and --dual-modulation exclude each other");
    }
    const DisplayClass cls = displayClassFromString(o.displayClass);
    std::vector<CurvePoint> points;
    for (const auto& r : m.readings) points.push_back({double(r.ddl), r.emitted.cd_m2});
    // With a clipped top, the response ends where the plateau starts.
    const CharacteristicCurve curve(points, m.clipped.empty() ? m.maxDdl : m.readings.back().ddl, m.origin);
    const Luminance amb{*ambient};
    const std::string date = utcTimestamp();
    const std::string name = o.name.empty() ? fs::path(o.measurements).stem().string() : o.name;
    const std::string source = fs::path(o.measurements).filename().string();
    Outputs out{fs::path(o.out), o.history.empty() ? fs::path(o.out) / "qa_history.jsonl" : fs::path(o.history), {}, o.overwrite};
    SessionRecord rec;
    rec.date = date;
    rec.displayName = name;
    if (!o.serial.empty()) rec.serial = o.serial;
    rec.measurements = fs::path(o.measurements).string();
    rec.ambient = amb;
    rec.readings = m.readings;
    rec.software = "hdrvr " HDRVR_VERSION;
    nlohmann::json summary;

    if (o.pq) {
        const int bits = bitsOfMaxDdl(m.maxDdl);
        const bool narrow = o.pqRange == "narrow";
        const PqTrackingReport measured = assessPqTracking(m, bits, narrow, amb);
        const auto lut = pqCorrectionLut(curve, bits, narrow);
        const PqTrackingReport corrected = assessPqTracking(pqCorrectedReadings(m, curve, lut), bits, narrow, amb);
        const auto profile = pqCalibratedProfile(
            name, o.description.empty() ? "PQ monitor, ST 2084 correction from " + source + " (" + date + ")" : o.description,
            curve, bits, narrow, amb, lut, date, source);
        rec.pqTracking = measured;
        writeOutputs(out, profile, pqTrackingReportToJson(measured, &corrected),
                     {{"pq_tracking.png", pqTrackingPlot(measured, &corrected)}}, rec);
        summary = {{"pass", measured.pass},
                   {"max_error_jnd", measured.maxAbsErrorJnd},
                   {"mean_error_jnd", measured.meanAbsErrorJnd},
                   {"clipped", measured.clippedCount},
                   {"corrected_max_error_jnd", corrected.maxAbsErrorJnd},
                   {"bits", bits}};
        if (!o.json)
            std::cout << std::fixed << std::setprecision(2) << name << ": PQ " << bits << "-bit " << o.pqRange << " range, "
                      << m.readings.size() << " readings: " << (measured.pass ? "tracks" : "does NOT track")
                      << " ST 2084 (max " << measured.maxAbsErrorJnd << " JND, mean " << measured.meanAbsErrorJnd
                      << " JND, " << measured.clippedCount << " codes outside the display's range); through the "
                      << "correction LUT: max " << corrected.maxAbsErrorJnd << " JND\n";
    } else {
        const GsdfAssessment assessed = assessGsdfCalibration(curve, amb, cls, o.bits);
        const GsdfLut& lut = assessed.lut;
        const ConformanceReport& measured = assessed.measured;
        const ConformanceReport& predicted = assessed.predicted;
        rec.result = measured;
        rec.displayClass = cls;
        rec.predictedMaxDeviationPercent = predicted.maxDeviationPercent;
        std::optional<BacklightPsfFit> psf;
        std::optional<DisplayProfile> profile;
        nlohmann::json report = nlohmann::json::parse(conformanceReportToJson(measured, &predicted));
        if (!o.dualModulation.empty()) {
            const DisplayProfile base = profileLibrary().load(o.dualModulation);
            psf = fitBacklightPsf(readExr(o.psfCapture).luminance, *o.ledSpacing);
            profile = dualModulationCalibratedProfile(base, name, *psf, &curve);
            rec.psf = psf;
            report["psf"] = {{"capture", o.psfCapture},
                             {"led_spacing_px", *o.ledSpacing},
                             {"sigma", psf->sigma},
                             {"centre_px", {psf->centreX, psf->centreY}},
                             {"peak_cd_m2", psf->peak_cd_m2},
                             {"background_cd_m2", psf->background_cd_m2},
                             {"rms_residual", psf->rmsResidual},
                             {"radial_step", psf->radialStep},
                             {"radial", psf->radial}};
        } else {
            CalibrationMetadata meta{date, source, cls, measured.maxDeviationPercent, predicted.maxDeviationPercent};
            profile = calibratedProfile(
                name, o.description.empty() ? "GSDF-calibrated from " + source + " (" + date + ")" : o.description, curve,
                lut, meta);
        }
        writeOutputs(out, *profile, jsonText(report) + "\n",
                     {{"response.png", conformanceResponsePlot(measured, &predicted)},
                      {"deviation.png", conformanceDeviationPlot(measured, &predicted)}},
                     rec);
        summary = {{"pass", measured.pass},
                   {"max_deviation_percent", measured.maxDeviationPercent},
                   {"failing_steps", measured.failingSteps},
                   {"luminance_ratio", measured.luminanceRatio},
                   {"jnd_steps", measured.jndSteps},
                   {"ambient_pass", measured.ambientPass},
                   {"predicted_pass", predicted.pass},
                   {"predicted_max_deviation_percent", predicted.maxDeviationPercent},
                   {"input_bits", o.bits}};
        if (psf) summary["psf_sigma"] = psf->sigma;
        if (!o.json) {
            std::cout << std::fixed << std::setprecision(1) << name << ": " << m.readings.size() << " readings, DDL 0.."
                      << m.maxDdl << ", L' " << std::setprecision(3) << measured.minAtEye.cd_m2 << " … "
                      << std::setprecision(1) << measured.maxAtEye.cd_m2 << " cd/m² (ambient " << std::setprecision(3)
                      << amb.cd_m2 << "), " << measured.jndSteps << " JND steps\n"
                      << std::setprecision(1) << "  as measured: " << (measured.pass ? "PASS" : "FAIL") << " ("
                      << toString(cls) << "): max contrast-response deviation " << measured.maxDeviationPercent
                      << " % (±" << measured.tolerancePercent << " %), " << measured.failingSteps << "/"
                      << measured.steps.size() << " steps fail; luminance ratio " << std::setprecision(0)
                      << measured.luminanceRatio << " (>= " << measured.requiredRatio
                      << (measured.luminanceRatioPass ? ", ok" : ", FAIL") << "); ambient/black " << std::setprecision(2)
                      << measured.ambientToBlack << (measured.ambientPass ? " (ok)" : " (FAIL: > 0.67)") << "\n"
                      << "  calibrated (" << o.bits << "-bit LUT, predicted): max deviation " << std::setprecision(1)
                      << predicted.maxDeviationPercent << " % → "
                      << (predicted.contrastPass ? "conforms" : "does not conform") << "\n";
            if (psf)
                std::cout << std::setprecision(3) << "  backlight PSF: sigma " << psf->sigma << " LED spacings (rms residual "
                          << 100 * psf->rmsResidual << " % of peak)\n";
        }
    }
    if (o.json) {
        summary["ambient_cd_m2"] = amb.cd_m2;
        summary["files"] = out.files;
        summary["history"] = out.history.string();
        printJson(summary);
    } else {
        std::cout << "  wrote";
        for (const auto& f : out.files) std::cout << " " << f;
        std::cout << "; history " << out.history.string() << "\n";
    }
    return kOk;
}

}  // namespace

void addCalibrateCommand(CLI::App& app, Registry& r) {
    auto o = std::make_shared<CalibrateOptions>();
    auto* sub = app.add_subcommand("calibrate", "Calibrate a display from photometer readings: GSDF LUT and AAPM TG18 "
                                                "conformance; PQ tracking; dual-modulation backlight PSF");
    sub->add_option("--measurements", o->measurements, "Readings: CSV `ddl,cd_m2` or a DCMTK characteristic file (.lut)")
        ->required();
    sub->add_option("--ambient", o->ambient, "Reflected ambient luminance in cd/m² (default: the .lut's `amb` line)");
    sub->add_option("--class", o->displayClass, "Display class: primary (±10 %) or secondary (±20 %)")
        ->check(CLI::IsMember({"primary", "secondary"}));
    sub->add_option("--out", o->out,
                    "Output folder, written as one set: a new or empty folder, or an earlier calibrate result (replaced "
                    "whole; its qa_history.jsonl carried over)")
        ->required();
    sub->add_flag("--overwrite", o->overwrite, "Write into an output folder that holds other files (same-named files are replaced)");
    sub->add_option("--bits", o->bits, "Input bits of the GSDF calibration LUT")->check(CLI::IsMember({8, 10, 12}));
    sub->add_option("--name", o->name, "Display (profile) name (default: the measurement file's stem)");
    sub->add_option("--serial", o->serial, "Display serial number, kept in the session record");
    sub->add_option("--description", o->description, "Profile description");
    sub->add_option("--history", o->history, "QA history file to append to (default: OUT/qa_history.jsonl)");
    sub->add_flag("--pq", o->pq, "Readings are PQ code values: measure ST 2084 tracking, build a correction LUT");
    sub->add_option("--pq-range", o->pqRange, "PQ signal range: full or narrow (BT.2100)")
        ->check(CLI::IsMember({"full", "narrow"}));
    sub->add_option("--dual-modulation", o->dualModulation,
                    "Base dual-modulation profile (name or file); readings are the panel at full backlight");
    sub->add_option("--psf-capture", o->psfCapture, "EXR (cd/m²) of a single lit LED, for --dual-modulation");
    sub->add_option("--led-spacing", o->ledSpacing, "LED spacing in capture pixels, for --dual-modulation")
        ->check(CLI::PositiveNumber);
    sub->add_flag("--json", o->json, "Print one JSON object");
    r.add(sub, [o]() { return runCalibrate(*o); });
}

}  // namespace hdrvr::cli
