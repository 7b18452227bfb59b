#pragma once
// Writes a DisplayFrame as files into a folder, with report.json (names per DESIGN.md):
//   dual-modulation: backlight.png (16-bit drive values), panel.png, simulated.exr, jnd_error.exr
//   pq: pq.png (10-bit codes in a 16-bit PNG, value = code × 64), simulated.exr, jnd_error.exr
//   sdr: display.png (8/16-bit drive levels), simulated.exr, jnd_error.exr
// report.json: {"profile", "kind", "width", "height", "jnd_error": {"mean","p99","max","worst_x","worst_y"},
//   "clipped_pixels", "extrapolated_pixels", "nonfinite_pixels", "seconds", "jnd_min", "jnd_max", "jnd_steps",
//   "warnings" (DisplayFrame::warnings), "files"}; dual-modulation adds "backlight", "factorization"
//   ("jnd-optimal" or "seetzen"; jnd-optimal adds "factorization_kept_seetzen"), "clipped_halo_pixels" and "clipped_backlight_dim_pixels"
#include "hdr/present.h"
#include "hdr/progress.h"

#include <filesystem>
#include <string>

namespace hdrvr {

// Returns report.json's text. Creates `dir` if needed; throws Error naming the file it cannot write,
// Cancelled when `progress` ("write", counting the image files) returns false.
std::string writeDisplayFrame(const DisplayFrame& frame, const DisplayProfile& profile, const std::filesystem::path& dir,
                              const ProgressCallback& progress = {});

}  // namespace hdrvr
