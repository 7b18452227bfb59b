// The DICOM half of volume_import.h over src/dicom (SeriesScanner / VolumeLoader, the head phantom).
#include "app/viewer/volume_import.h"

#include "dicom/head_phantom.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"

namespace hdrvr::viewer {

bool dicomImportAvailable() { return true; }

namespace detail {

bool dicomScan(const std::filesystem::path& path, const ProgressCallback& progress, ScanResult& out) {
    auto report = std::make_shared<dicom::ScanReport>(dicom::scanSeries(path, progress));
    for (const auto& s : report->series) {
        SeriesEntry e;
        e.label = "series " + std::to_string(s.number) + (s.stack ? " #" + std::to_string(s.stack) : std::string());
        e.kind = s.kind;
        e.modality = s.modality;
        e.description = s.description;
        e.dims = s.dims;
        e.spacing_mm = s.spacing_mm;
        e.slices = s.slices;
        e.warnings = s.warnings;
        if (!s.splitReason.empty()) e.warnings.push_back("split from its series: " + s.splitReason);
        e.patientName = s.patientName;
        e.patientId = s.patientId;
        out.series.push_back(std::move(e));
    }
    out.filesSeen = report->filesSeen;
    out.skippedFiles = report->skippedFiles;
    for (const auto& k : report->skipped) out.skipped.push_back(k.path + ": " + k.reason);
    out.warnings = report->warnings;
    if (report->duplicateInstances > 0)
        out.warnings.push_back(std::to_string(report->duplicateInstances) + " duplicate instances dropped");
    out.native = report;
    return true;
}

LoadedSeries dicomLoad(const ScanResult& scan, int index, const ProgressCallback& progress) {
    const auto* report = static_cast<const dicom::ScanReport*>(scan.native.get());
    if (!report || index < 0 || index >= int(report->series.size()))
        throw InputError("import: series index " + std::to_string(index) + " is not in the scan of '" +
                         scan.path.string() + "'");
    const dicom::SeriesInfo& s = report->series[index];
    dicom::LoadOptions options;
    options.progress = progress;
    dicom::LoadedVolume loaded = dicom::loadSeries(s, options);
    LoadedSeries out;
    out.volume = std::make_shared<Volume>(std::move(loaded.volume));
    out.warnings = std::move(loaded.report.warnings);
    out.patientName = s.patientName;
    out.patientId = s.patientId;
    out.label = scan.series[index].label;
    return out;
}

LoadedSeries dicomDefault() {
    LoadedSeries out;
    out.volume = std::make_shared<Volume>(dicom::loadDefaultPhantom());
    out.label = "built-in head phantom";
    if (out.volume->description.empty()) out.volume->description = "built-in head phantom";
    return out;
}

}  // namespace detail
}  // namespace hdrvr::viewer
