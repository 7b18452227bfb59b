#pragma once
// Where `hdrvr render` (and the benchmarks) get their volume from: one function, so the DICOM importer,
// NRRD and the built-in phantom plug in at one place.
#include "core/progress.h"
#include "render/camera.h"
#include "core/volume.h"

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hdrvr::cli {

struct RenderInput {
    std::shared_ptr<Volume> volume;
    std::string source;  // what was read, as given (a path may carry patient identity: see sourceForReport)
    // What the importer noticed (skipped or unreadable files, tilt, uneven spacing, assumed spacing…):
    // shown on stderr and stored in report.json's `warnings`.
    std::vector<std::string> warnings;
};

// `source` for a stored report: as given with `showPhi`; otherwise a path is withheld (folder names
// often carry patient names) and replaced by its kind and a hash that tells two inputs apart.
std::string sourceForReport(const RenderInput& in, bool showPhi);

// A --raw spec; else INPUT: empty = the built-in phantom (through the DICOM importer), .nrrd/.nhdr,
// a Stanford CT head folder, or DICOM (folder, DICOMDIR, file; `series` = UID or index, default the
// largest intact CT volume). Throws InputError naming what is wrong and what is accepted, Cancelled when
// `progress` (the DICOM scan and load, the phantom's writing) returns false.
RenderInput resolveRenderInput(const std::string& input, const std::string& rawSpec, const std::string& series = {},
                               const ProgressCallback& progress = {});

// INPUT, --series and --raw as resolveRenderInput takes them, for the commands that read a volume.
void addVolumeInputOptions(CLI::App* sub, std::string& input, std::string& raw, std::string& series);

// A patient point "X,Y,Z" (three finite numbers, mm, LPS) given to `option` (named in the error).
Vec3 parsePatientPoint(const std::string& text, const std::string& option);

}  // namespace hdrvr::cli
