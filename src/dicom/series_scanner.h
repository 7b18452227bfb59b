#pragma once
// SeriesScanner: from a folder, a DICOMDIR or a single file to the list of image stacks in it.
// Headers only (PixelData is not read), files read in parallel. Broken files are counted and
// listed with their reason, never fatal.
#include "dicom/dicom_header.h"
#include "dicom/stack_geometry.h"
#include "core/progress.h"

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr::dicom {

// One loadable stack: a DICOM series, or one part of it where the series holds several stacks.
struct SeriesInfo {
    std::string uid;            // SeriesInstanceUID
    std::string studyUid;       // StudyInstanceUID (of its first frame)
    int stack = 0;              // 0 unless the series was split; then 1, 2, …
    std::string splitReason;    // why the series was split ("" when not): "ImageType LOCALIZER", …
    std::string kind;           // "volume", "localizer", "secondary_capture", "single_image"
    std::string modality, description;
    int number = 0;             // SeriesNumber
    std::array<int, 3> dims{0, 0, 0};            // columns, rows, slices
    std::array<double, 3> spacing_mm{0, 0, 0};   // along i, j and the slice normal (regular gap)
    int slices = 0;
    std::vector<std::string> transferSyntaxes;   // UIDs
    std::vector<std::string> warnings;
    std::string patientName, patientId;          // PHI: print only with --show-phi
    std::vector<FrameHeader> frames;             // sorted by position on the normal
    StackGeometry geometry;
};

struct SkippedFile {
    std::string path;
    std::string reason;
};

struct ScanReport {
    std::vector<SeriesInfo> series;    // ordered by SeriesNumber, then UID, then stack
    int filesSeen = 0;
    int skippedFiles = 0;              // not DICOM, unreadable, or DICOM without pixel data
    std::vector<SkippedFile> skipped;  // each with its reason
    int duplicateInstances = 0;        // identical SOP Instance UIDs dropped
    std::vector<std::string> warnings; // DICOMDIR refusals and the like
};

// Scans `path`: a folder (recursive; a DICOMDIR in it is used for the files it references, the
// rest of the tree is still scanned), a DICOMDIR file, or one DICOM file. Throws hdrvr::InputError
// only when `path` does not exist; hdrvr::Cancelled when progress returns false.
ScanReport scanSeries(const std::filesystem::path& path, const ProgressCallback& progress = {});

// The grouping half of the scan (no I/O): series by SeriesInstanceUID, split into stacks by size,
// orientation, ImageType, temporal position / acquisition and duplicate positions; identical SOP
// Instance UIDs dropped as duplicates.
ScanReport groupSeries(std::vector<FrameHeader> frames);

// Selects a series by its UID (the first stack of a split series, or "UID#stack") or by its index
// in report.series. Throws hdrvr::InputError listing the valid choices.
const SeriesInfo& selectSeries(const ScanReport& report, const std::string& uidOrIndex);

// The series a reader means when none is named: a stack whose native PixelData holds what its
// Rows×Columns claim, before one that does not (a slice with corrupted Rows/Columns must not win by
// its claimed size); then a volume before a single image, localizer or screenshot; then CT; then the
// most voxels. Null when the report has no series.
const SeriesInfo* defaultSeries(const ScanReport& report);

}  // namespace hdrvr::dicom
