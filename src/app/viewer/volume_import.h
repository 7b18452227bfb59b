#pragma once
// The viewer's view of importing (an adapter over src/dicom's SeriesScanner / VolumeLoader): scan a
// path into a list of series the browser shows, load one of them into a Volume. Also understands the
// raw classic volumes (the Stanford CT head folder, "FILE:WxHxD:TYPE[:SXxSYxSZ]"). Nothing here takes
// the application down: a broken file becomes a skipped entry with its reason, a failed load an
// InputError the dialog shows. Patient identity travels separately and is shown only on request.
#include "core/progress.h"
#include "core/volume.h"

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hdrvr::viewer {

struct SeriesEntry {
    std::string label;        // "series 201 #1" or the file name
    std::string kind;         // "volume", "localizer", "secondary_capture", "single_image", "raw"
    std::string modality, description;
    std::array<int, 3> dims{0, 0, 0};
    std::array<double, 3> spacing_mm{0, 0, 0};
    int slices = 0;
    std::vector<std::string> warnings;
    std::string patientName, patientId;  // PHI
};

struct ScanResult {
    std::filesystem::path path;
    std::vector<SeriesEntry> series;
    int filesSeen = 0, skippedFiles = 0;
    std::vector<std::string> skipped;   // "file: reason"
    std::vector<std::string> warnings;
    std::shared_ptr<const void> native; // the importer's own report, for load()
};

struct LoadedSeries {
    std::shared_ptr<Volume> volume;
    std::vector<std::string> warnings;  // all of them: the scan's for this series and the folder, then the loader's
    std::string patientName, patientId;  // PHI
    std::string label;
};

// Throws InputError when `path` does not exist; Cancelled when progress returns false.
ScanResult scanForSeries(const std::filesystem::path& path, const ProgressCallback& progress = {});
// Throws InputError (undecodable, inconsistent, …) or Cancelled.
LoadedSeries loadScannedSeries(const ScanResult& scan, int index, const ProgressCallback& progress = {});
// Whether this build has the DICOM importer (src/dicom).
bool dicomImportAvailable();
// The volume shown with no argument: the built-in phantom (through the DICOM importer when this build
// has it, else the synthetic head of synthetic_head.h).
LoadedSeries defaultVolume();

namespace detail {
// The DICOM half (volume_import_dicom.cpp, or volume_import_raw.cpp in a build without src/dicom).
bool dicomScan(const std::filesystem::path& path, const ProgressCallback& progress, ScanResult& out);
LoadedSeries dicomLoad(const ScanResult& scan, int index, const ProgressCallback& progress);
LoadedSeries dicomDefault();
}  // namespace detail

}  // namespace hdrvr::viewer
