// The DICOM half of volume_import.h for a build without src/dicom: no DICOM scanning; the default
// volume is the synthetic head built in code.
#include "app/viewer/synthetic_head.h"
#include "app/viewer/volume_import.h"

#include "core/error.h"

namespace hdrvr::viewer {

bool dicomImportAvailable() { return false; }

namespace detail {
bool dicomScan(const std::filesystem::path&, const ProgressCallback&, ScanResult&) { return false; }

LoadedSeries dicomLoad(const ScanResult& scan, int index, const ProgressCallback&) {
    throw InputError("import: series " + std::to_string(index) + " of '" + scan.path.string() +
                     "' needs the DICOM importer, which this build does not have");
}

LoadedSeries dicomDefault() {
    LoadedSeries out;
    out.volume = std::make_shared<Volume>(syntheticHead());
    out.label = "synthetic head";
    return out;
}
}  // namespace detail

}  // namespace hdrvr::viewer
