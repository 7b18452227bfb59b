#pragma once
// The built-in CT head phantom (hdr/head_phantom_model.h: an analytic head integrated over the voxels
// of an anisotropic grid, partial volume as a scanner's voxels are) written as a real DICOM CT series
// through DCMTK (12-bit unsigned, intercept −1024 HU).
// It is hdrvr's default input: `hdrvr render` with no input reads it back through the importer.
#include "core/progress.h"
#include "core/volume.h"
#include "core/head_phantom_model.h"

#include <array>
#include <filesystem>
#include <string>

namespace hdrvr::dicom {

struct HeadPhantomSpec {
    int columns = 160, rows = 160, slices = 64;
    double pixel_mm = 1.25;  // in-plane; 160 × 1.25 mm = 200 mm field of view holds an adult head
    double slice_mm = 2.5;   // slice spacing (anisotropic on purpose)
    // PatientPosition (0018,5100), PS3.3 C.7.3.1.1.2: head first, supine.
    std::string patient_position = "HFS";
    // Orientation of the written series, for orientation tests; the defaults are a plain axial stack.
    // ImageOrientationPatient: the row and column direction cosines (LPS, unit and orthogonal). The
    // grid is centred on the head either way; slice k lies along the normal row × column.
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    bool reverse_stack = false;       // files CT0001… run against the normal (an axial stack superior → inferior)
    bool left_marker = false;         // a dense bead (3000 HU, radius 8 mm) at (40, 0, 30) mm: the patient's left
};

// The model and its voxels (headPhantomHu, headPhantomVoxelHu) live in hdr/head_phantom_model.h,
// below this writer and the renderer alike; named here too for the importer's callers.
using hdrvr::headPhantomHu;
using hdrvr::headPhantomVoxelHu;

// The phantom's SeriesDescription: "HEAD PHANTOM 2.5MM 160x160x64" (slice thickness, then columns,
// rows and slices), as CT scanners name a series by its thickness.
std::string headPhantomSeriesDescription(const HeadPhantomSpec& spec);

// Writes `spec.slices` files CT0001.dcm … into `dir` (created if needed): a CT Image IOD (PS3.3
// A.3) that dicom3tools' dciodvfy accepts without errors. Every write is a new study: Study, Series,
// Frame of Reference and SOP Instance UIDs come from generateUid (dicom/uid.h), and StudyDate/Time
// are the time of the write (UTC), so two writes of the same spec give the same pixels and geometry
// but not identical files. SliceThickness is spec.slice_mm (the voxels integrate over that depth)
// and SeriesDescription names the thickness and grid. Each file is written whole or not at all
// (writeFileAtomically), and the first that fails ends the writing. Throws hdrvr::InputError when the
// spec is not positive or names no PS3.3 patient position, hdrvr::OutputError naming the file or
// folder and the system's reason when it cannot be written or encoded, hdrvr::Cancelled when
// progress ("write", slices) returns false.
void writeHeadPhantom(const std::filesystem::path& dir, const HeadPhantomSpec& spec = {}, const ProgressCallback& progress = {});

// Writes the phantom into a private temporary folder, reads it back through SeriesScanner and
// VolumeLoader, removes the folder and returns the volume. `progress` sees each of those stages.
Volume loadDefaultPhantom(const HeadPhantomSpec& spec = {}, const ProgressCallback& progress = {});

}  // namespace hdrvr::dicom
