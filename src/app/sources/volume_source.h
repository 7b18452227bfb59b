#pragma once
// Where a volume comes from, for the command line and the viewer alike: a path or spec → the
// candidate volumes it holds → one of them loaded, with its warnings and a description that is safe
// to store in a report. The formats:
//   - DICOM: a folder (scanned recursively), a DICOMDIR or one file, through src/dicom's
//     SeriesScanner and VolumeLoader; every series (stack) is a candidate, and the one chosen when
//     none is named is dicom::defaultSeries's (the largest intact CT volume);
//   - NRRD: a file ending in .nrrd or .nhdr (render/nrrd.h);
//   - the Stanford CT head folder, CThead.1 … CThead.N (render/raw_volume.h);
//   - a raw spec FILE:WxHxD:TYPE[:SXxSYxSZ] (render/raw_volume.h), read only when loaded;
//   - no input: the built-in CT head phantom, written as DICOM and read back through the importer.
// Standard library, src/dicom and the render layer's readers; no Qt (the viewer wraps it). Nothing
// here prints: warnings come back in the result.
#include "core/progress.h"
#include "core/volume.h"

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hdrvr::sources {

// One volume a source holds, as a series browser lists it.
struct Candidate {
    std::string label;  // "series 201 #1" (DICOM), else the file or folder name
    // DICOM: "volume", "localizer", "secondary_capture", "single_image"; NRRD: "volume"; the
    // Stanford CT head and raw specs: "raw".
    std::string kind;
    std::string modality, description;
    std::array<int, 3> dims{0, 0, 0};
    std::array<double, 3> spacing_mm{0, 0, 0};
    int slices = 0;
    std::vector<std::string> warnings;   // the scanner's for this candidate (tilt, spacing, why it was split)
    std::string patientName, patientId;  // PHI: show only on request
};

struct SourceDetail;  // the reader's own scan (volume_source.cpp)

struct SourceScan {
    std::filesystem::path path;  // as given (a raw spec as its text)
    std::vector<Candidate> series;
    int filesSeen = 0, skippedFiles = 0;
    std::vector<std::string> skipped;   // "file: reason"
    std::vector<std::string> warnings;  // the source's own (DICOMDIR refusals, duplicate instances dropped)
    std::shared_ptr<const SourceDetail> detail;
};

struct LoadedVolume {
    std::shared_ptr<Volume> volume;
    // All of them, each once: the candidate's, the source's, the files skipped, then the loader's.
    std::vector<std::string> warnings;
    std::string patientName, patientId;  // PHI
    std::string label;                   // the candidate's label
    // DICOM: a file of the loaded series (its first frame's), whose patient and study a derived
    // image (a Secondary Capture of a rendering) copies; empty for other formats and the built-in
    // phantom, whose files are gone once it is loaded.
    std::filesystem::path dicomInstance;
    // What was read, as given: "built-in phantom", "raw:SPEC", PATH or "PATH (series N)". A path may
    // carry patient identity: store reportSource() instead.
    std::string source;
    // How to read it again (a saved scene): the path or raw spec as scanned ("" for the built-in
    // phantom) and, for DICOM, the chooseCandidate selector ("UID" or "UID#stack") with the Series
    // and Study Instance UIDs. No patient identity.
    std::string input, selector, seriesUid, studyUid;
};

// Scans `path`: a raw spec (a FILE:WxHxD:TYPE text naming no existing file), a NRRD file, a Stanford
// CT head folder or DICOM. A DICOM folder without series scans to an empty list. Throws InputError
// when `path` does not exist or a raw spec does not parse, Cancelled when `progress` returns false.
SourceScan scanSource(const std::filesystem::path& path, const ProgressCallback& progress = {});

// The candidate `uidOrIndex` names (a DICOM series UID, "UID#stack", or an index in scan.series), or
// with "" the default one (dicom::defaultSeries for DICOM, else the only one). Throws InputError
// listing the valid choices, or saying the scan holds no volume.
int chooseCandidate(const SourceScan& scan, const std::string& uidOrIndex = {});

// Loads scan.series[index] (index from chooseCandidate or a browser). Throws InputError (undecodable,
// inconsistent, too short, an index not in the scan…) or Cancelled.
LoadedVolume loadCandidate(const SourceScan& scan, int index, const ProgressCallback& progress = {});

// The built-in CT head phantom (dicom/head_phantom.h), written and read back through the importer.
LoadedVolume loadBuiltInPhantom(const ProgressCallback& progress = {});

// The command line's one call: `rawSpec` when given, else INPUT (empty: the built-in phantom), with
// `series` as chooseCandidate takes it. Throws InputError naming what is wrong and what is accepted
// (a source with no volume included), Cancelled.
LoadedVolume resolveVolume(const std::string& input, const std::string& rawSpec, const std::string& series = {},
                           const ProgressCallback& progress = {});

// A saved scene's study (render/io/scene_json.h): the built-in phantom for an empty path, else the
// path with the scene's series selector. Throws InputError naming `sceneFile`, the path and the UIDs
// when the path is gone, or when what it holds now is another series or study than the scene's.
LoadedVolume loadStudy(const std::string& path, const std::string& selector, const std::string& seriesUid,
                       const std::string& studyUid, const std::string& sceneFile, const ProgressCallback& progress = {});

// `loaded.source` for a stored report: as given with `showPhi` (and for the built-in phantom);
// otherwise the path is withheld (folder names often carry patient names) and replaced by its kind
// and a hash that tells two inputs apart.
std::string reportSource(const LoadedVolume& loaded, bool showPhi);

}  // namespace hdrvr::sources
