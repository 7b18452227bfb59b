#pragma once
// Where `hdrvr render` (and the benchmarks) get their volume from: one function, so the DICOM importer,
// NRRD and the built-in phantom plug in at one place.
#include "hdr/progress.h"
#include "render/volume.h"

#include <memory>
#include <string>

namespace hdrvr::cli {

struct RenderInput {
    std::shared_ptr<Volume> volume;
    std::string source;  // what was read, for reports (never patient identity)
};

// A --raw spec; else INPUT: empty = the built-in phantom (through the DICOM importer), .nrrd/.nhdr,
// a Stanford CT head folder, or DICOM (folder, DICOMDIR, file; `series` = UID or index, default the
// largest CT series). Throws InputError naming what is wrong and what is accepted, Cancelled when
// `progress` (the DICOM scan and load, the phantom's writing) returns false.
RenderInput resolveRenderInput(const std::string& input, const std::string& rawSpec, const std::string& series = {},
                               const ProgressCallback& progress = {});

}  // namespace hdrvr::cli
