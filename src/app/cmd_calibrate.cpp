// hdrvr calibrate --measurements FILE --ambient L --class primary|secondary --out DIR
//                 [--bits 8|10|12] [--name NAME] [--serial S] [--history FILE] [--json]
//
// Reads photometer readings (CSV `ddl,cd_m2` or a DCMTK .lut), builds the GSDF calibration LUT
// (PS3.14), judges conformance (AAPM TG18) before and — predicted — after calibration, and writes
//   DIR/profile.json   the calibrated display profile (panel table + calibration LUT)
//   DIR/report.json    pass, max_deviation_percent, luminance_ratio, jnd_steps, every step, the rules
//   DIR/response.png   measured vs GSDF target (log luminance vs input level)
//   DIR/deviation.png  contrast-response deviation per JND step with the class tolerance
//   DIR/session.json   this session's record
// and appends the session record to the QA history (DIR/qa_history.jsonl or --history FILE).
// Exit codes: 0 done (whether or not the display conforms: see `pass`), 2 usage, 3 bad input,
// 4 cannot write the output.
#include "app/cli.h"
#include "hdr/calibration.h"
#include "hdr/calibration_json.h"
#include "hdr/conformance_plot.h"
#include "hdr/image_io.h"

#include <fstream>
#include <iomanip>
#include <iostream>

namespace hdrvr::cli {

namespace {

struct CalibrateOptions {
    std::string measurements, displayClass = "primary", out, name, serial, description, history;
    std::optional<double> ambient;
    int bits = 8;
    bool json = false;
};

void writeText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw Error(file.string() + ": cannot be written");
}

int runCalibrate(const CalibrateOptions& o) {
    namespace fs = std::filesystem;
    const MeasurementSet m = readMeasurements(o.measurements);
    const std::optional<double> ambient = o.ambient ? o.ambient : m.ambient_cd_m2;
    if (!ambient) {
        std::cerr << "hdrvr: calibrate: no ambient luminance: give --ambient L (cd/m²; 0 for a dark room) — "
                  << o.measurements << " has no `amb` line\n";
        return kUsage;
    }
    const DisplayClass cls = displayClassFromString(o.displayClass);
    const CharacteristicCurve curve(m);
    const Luminance amb{*ambient};
    const GsdfLut lut = gsdfCalibrationLut(curve, amb, o.bits);

    std::vector<CurvePoint> levels;
    for (const auto& r : m.readings) levels.push_back({double(r.ddl), r.emitted.cd_m2});
    const ConformanceReport measured = assessConformance(levels, m.maxDdl, amb, cls);
    const ConformanceReport predicted =
        assessConformance(predictedCalibratedLevels(curve, lut), double(lut.ddl.size() - 1), amb, cls);

    const std::string date = utcTimestamp();
    const std::string name = o.name.empty() ? fs::path(o.measurements).stem().string() : o.name;
    CalibrationMetadata meta{date, fs::path(o.measurements).filename().string(), cls, measured.maxDeviationPercent,
                             predicted.maxDeviationPercent};
    const std::string description =
        o.description.empty() ? "GSDF-calibrated from " + meta.measurements + " (" + date + ")" : o.description;
    const DisplayProfile profile = calibratedProfile(name, description, curve, lut, meta);

    const fs::path dir(o.out);
    const fs::path history = o.history.empty() ? dir / "qa_history.jsonl" : fs::path(o.history);
    SessionRecord rec{date, name, o.serial.empty() ? std::nullopt : std::optional<std::string>(o.serial),
                      fs::path(o.measurements).string(), amb, m.readings, measured, predicted.maxDeviationPercent,
                      (dir / "profile.json").string()};
    try {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) throw Error(dir.string() + ": cannot be created (" + ec.message() + ")");
        writeText(dir / "profile.json", displayProfileToJson(profile));
        writeText(dir / "report.json", conformanceReportToJson(measured, &predicted));
        const auto response = conformanceResponsePlot(measured, &predicted);
        writePng8(dir / "response.png", response.width(), response.height(), 3, response.render());
        const auto deviation = conformanceDeviationPlot(measured, &predicted);
        writePng8(dir / "deviation.png", deviation.width(), deviation.height(), 3, deviation.render());
        writeText(dir / "session.json", nlohmann::json::parse(sessionRecordToJson(rec)).dump(2) + "\n");
        appendSessionRecord(history, rec);
    } catch (const InputError&) {
        throw;
    } catch (const Error& e) {
        std::cerr << "hdrvr: calibrate: " << e.what() << "\n";
        return kOutput;
    }

    if (o.json) {
        printJson({{"pass", measured.pass},
                   {"max_deviation_percent", measured.maxDeviationPercent},
                   {"failing_steps", measured.failingSteps},
                   {"luminance_ratio", measured.luminanceRatio},
                   {"jnd_steps", measured.jndSteps},
                   {"ambient_cd_m2", amb.cd_m2},
                   {"ambient_pass", measured.ambientPass},
                   {"predicted_pass", predicted.pass},
                   {"predicted_max_deviation_percent", predicted.maxDeviationPercent},
                   {"input_bits", o.bits},
                   {"profile", (dir / "profile.json").string()},
                   {"report", (dir / "report.json").string()},
                   {"plots", {(dir / "response.png").string(), (dir / "deviation.png").string()}},
                   {"history", history.string()}});
        return kOk;
    }
    std::cout << std::fixed << std::setprecision(1) << name << ": " << m.readings.size() << " readings, DDL 0.."
              << m.maxDdl << ", L' " << std::setprecision(3) << measured.minAtEye.cd_m2 << " … "
              << std::setprecision(1) << measured.maxAtEye.cd_m2 << " cd/m² (ambient " << std::setprecision(3)
              << amb.cd_m2 << "), " << measured.jndSteps << " JND steps\n"
              << std::setprecision(1) << "  as measured: " << (measured.pass ? "PASS" : "FAIL") << " (" << toString(cls)
              << "): max contrast-response deviation " << measured.maxDeviationPercent << " % (±"
              << measured.tolerancePercent << " %), " << measured.failingSteps << "/" << measured.steps.size()
              << " steps fail; luminance ratio " << std::setprecision(0) << measured.luminanceRatio << " (>= "
              << measured.requiredRatio << (measured.luminanceRatioPass ? ", ok" : ", FAIL") << "); ambient/black "
              << std::setprecision(2) << measured.ambientToBlack << (measured.ambientPass ? " (ok)" : " (FAIL: > 0.67)")
              << "\n  calibrated (" << o.bits << "-bit LUT, predicted): max deviation " << std::setprecision(1)
              << predicted.maxDeviationPercent << " % → " << (predicted.contrastPass ? "conforms" : "does not conform")
              << "\n  wrote " << (dir / "profile.json").string() << ", report.json, response.png, deviation.png, session.json; "
              << "history " << history.string() << "\n";
    return kOk;
}

}  // namespace

void addCalibrateCommand(CLI::App& app, Registry& r) {
    auto o = std::make_shared<CalibrateOptions>();
    auto* sub = app.add_subcommand("calibrate", "Calibrate a display to the DICOM GSDF from photometer readings and "
                                                "report its conformance (AAPM TG18)");
    sub->add_option("--measurements", o->measurements, "Readings: CSV `ddl,cd_m2` or a DCMTK characteristic file (.lut)")
        ->required();
    sub->add_option("--ambient", o->ambient, "Reflected ambient luminance in cd/m² (default: the .lut's `amb` line)");
    sub->add_option("--class", o->displayClass, "Display class: primary (±10 %) or secondary (±20 %)")
        ->check(CLI::IsMember({"primary", "secondary"}));
    sub->add_option("--out", o->out, "Output folder")->required();
    sub->add_option("--bits", o->bits, "Input bits of the calibration LUT")->check(CLI::IsMember({8, 10, 12}));
    sub->add_option("--name", o->name, "Display (profile) name (default: the measurement file's stem)");
    sub->add_option("--serial", o->serial, "Display serial number, kept in the session record");
    sub->add_option("--description", o->description, "Profile description");
    sub->add_option("--history", o->history, "QA history file to append to (default: OUT/qa_history.jsonl)");
    sub->add_flag("--json", o->json, "Print one JSON object");
    r.add(sub, [o]() { return runCalibrate(*o); });
}

}  // namespace hdrvr::cli
