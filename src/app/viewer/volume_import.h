#pragma once
// The viewer's import: the volume resolver the command line uses (app/sources/volume_source.h),
// under the names of the series browser — scan a path (DICOM folder, DICOMDIR or file, NRRD, the
// Stanford CT head folder, FILE:WxHxD:TYPE[:SXxSYxSZ]) into the series it lists, load one of them.
// Nothing here takes the application down: a broken file becomes a skipped entry with its reason, a
// failed load an InputError the dialog shows. Patient identity travels separately and is shown
// only on request.
#include "app/sources/volume_source.h"

#include <filesystem>

namespace hdrvr::viewer {

using SeriesEntry = sources::Candidate;
using ScanResult = sources::SourceScan;
using LoadedSeries = sources::LoadedVolume;

// Throws InputError when `path` does not exist; Cancelled when progress returns false.
inline ScanResult scanForSeries(const std::filesystem::path& path, const ProgressCallback& progress = {}) {
    return sources::scanSource(path, progress);
}
// Throws InputError (undecodable, inconsistent, …) or Cancelled.
inline LoadedSeries loadScannedSeries(const ScanResult& scan, int index, const ProgressCallback& progress = {}) {
    return sources::loadCandidate(scan, index, progress);
}
// The volume shown with no argument: the built-in phantom, through the DICOM importer.
inline LoadedSeries defaultVolume() { return sources::loadBuiltInPhantom(); }

}  // namespace hdrvr::viewer
