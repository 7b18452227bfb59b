// hdrvr import PATH [--json] [--show-phi]            list the series in a folder / DICOMDIR / file
// hdrvr import PATH --series UID|INDEX --out F.nrrd  load one series and write it as NRRD
#include "app/cli.h"
#include "app/progress_line.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "render/io/nrrd.h"

#include <filesystem>
#include <iomanip>
#include <iostream>

namespace hdrvr::cli {
namespace fs = std::filesystem;

namespace {

nlohmann::json seriesJson(const dicom::SeriesInfo& s, size_t index, bool phi) {
    nlohmann::json j = {{"index", index},
                        {"uid", s.uid},
                        {"modality", s.modality},
                        {"description", s.description},
                        {"number", s.number},
                        {"kind", s.kind},
                        {"dims", s.dims},
                        {"spacing_mm", s.spacing_mm},
                        {"slices", s.slices},
                        {"transfer_syntaxes", s.transferSyntaxes},
                        {"warnings", s.warnings}};
    if (s.stack) {
        j["stack"] = s.stack;
        j["split_reason"] = s.splitReason;
    }
    if (s.geometry.tilted) j["tilt_deg"] = s.geometry.tiltDeg;
    if (phi) {
        j["patient_name"] = s.patientName;
        j["patient_id"] = s.patientId;
    }
    return j;
}

}  // namespace

void addImportCommand(CLI::App& app, Registry& r) {
    auto* sub = app.add_subcommand("import", "List the DICOM series in a folder, DICOMDIR or file; load one and write it as NRRD");
    struct Opts {
        std::string path, series, out;
        bool json = false, phi = false, noTilt = false, noResample = false;
    };
    auto o = std::make_shared<Opts>();
    sub->add_option("path", o->path, "Folder (scanned recursively), DICOMDIR or DICOM file")->required();
    auto* seriesOpt = sub->add_option("--series", o->series, "Series to load: its UID (UID#stack for a split series) or its index in the list");
    sub->add_option("--out", o->out, "Write the loaded series here as NRRD (LPS space directions, HU as float)")->needs(seriesOpt);
    sub->add_flag("--json", o->json, "Print one JSON object");
    sub->add_flag("--show-phi", o->phi, "Show patient name and ID (hidden by default)");
    sub->add_flag("--no-tilt-correction", o->noTilt, "Keep a gantry-tilted stack sheared");
    sub->add_flag("--no-resample", o->noResample, "Keep non-uniform slice spacing as it is");
    r.add(sub, [o]() -> int {
        const auto scan = dicom::scanSeries(o->path, app::cliProgress());
        if (o->series.empty()) {
            if (o->json) {
                nlohmann::json list = nlohmann::json::array();
                for (size_t i = 0; i < scan.series.size(); ++i) list.push_back(seriesJson(scan.series[i], i, o->phi));
                nlohmann::json skipped = nlohmann::json::array();
                for (const auto& s : scan.skipped) skipped.push_back({{"path", s.path}, {"reason", s.reason}});
                printJson({{"series", list},
                           {"skipped_files", scan.skippedFiles},
                           {"skipped", skipped},
                           {"files_seen", scan.filesSeen},
                           {"duplicate_instances", scan.duplicateInstances},
                           {"warnings", scan.warnings}});
                return kOk;
            }
            std::cout << scan.filesSeen << " files, " << scan.series.size() << " series, " << scan.skippedFiles << " skipped\n";
            for (size_t i = 0; i < scan.series.size(); ++i) {
                const auto& s = scan.series[i];
                std::cout << std::setw(3) << i << "  " << std::left << std::setw(4) << s.modality << std::right << " #"
                          << std::setw(4) << s.number << "  " << s.dims[0] << "x" << s.dims[1] << "x" << s.dims[2] << " @ "
                          << std::setprecision(4) << s.spacing_mm[0] << "x" << s.spacing_mm[1] << "x" << s.spacing_mm[2] << " mm  "
                          << s.kind << "  '" << s.description << "'";
                if (s.stack) std::cout << "  [stack " << s.stack << ": " << s.splitReason << "]";
                if (o->phi) std::cout << "  patient '" << s.patientName << "' id '" << s.patientId << "'";
                std::cout << "\n       " << s.uid << "\n";
                for (const auto& w : s.warnings) std::cout << "       warning: " << w << "\n";
            }
            for (const auto& s : scan.skipped) std::cout << "  skipped " << s.path << ": " << s.reason << "\n";
            for (const auto& w : scan.warnings) std::cout << "  warning: " << w << "\n";
            return kOk;
        }
        const auto& series = dicom::selectSeries(scan, o->series);
        dicom::LoadOptions lo;
        lo.correctTilt = !o->noTilt;
        lo.resampleUniform = !o->noResample;
        lo.progress = app::cliProgress();
        const auto loaded = dicom::loadSeries(series, lo);
        if (!o->out.empty()) {
            // An AtomicFile: the NRRD appears complete or not at all; a cancel while it is written
            // leaves nothing.
            writeNrrd(o->out, loaded.volume, app::cliProgress());
        }
        const auto& v = loaded.volume;
        const auto& rep = loaded.report;
        if (o->json) {
            nlohmann::json j = seriesJson(series, static_cast<size_t>(&series - scan.series.data()), o->phi);
            j["volume"] = {{"dims", v.dims},       {"spacing_mm", v.spacing_mm}, {"origin_mm", v.origin_mm},
                           {"axis", v.axis},       {"hu_min", rep.huMin},        {"hu_max", rep.huMax},
                           {"tilt_deg", rep.gantryTiltDeg}, {"tilt_corrected", rep.tiltCorrected},
                           {"resampled", rep.resampled},    {"source_slices", rep.sourceSlices},
                           {"fill_voxels", rep.fillVoxels}, {"warnings", rep.warnings}};
            if (v.padding) j["volume"]["padding"] = *v.padding;
            if (rep.headerGantryTiltDeg) j["volume"]["header_gantry_tilt_deg"] = *rep.headerGantryTiltDeg;
            if (!o->out.empty()) j["out"] = o->out;
            printJson(j);
            return kOk;
        }
        std::cout << "loaded " << v.dims[0] << "x" << v.dims[1] << "x" << v.dims[2] << " @ " << std::setprecision(5) << v.spacing_mm[0]
                  << "x" << v.spacing_mm[1] << "x" << v.spacing_mm[2] << " mm, HU " << rep.huMin << " … " << rep.huMax
                  << (rep.tiltCorrected ? ", tilt corrected" : "") << (rep.resampled ? ", resampled" : "") << "\n";
        for (const auto& w : rep.warnings) std::cout << "  " << w << "\n";
        if (!o->out.empty()) std::cout << "wrote " << o->out << "\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
