#pragma once
// Writes a DisplayFrame as files into a folder, with report.json (names per DESIGN.md):
//   dual-modulation: backlight.png (16-bit drive values), panel.png, simulated.exr, jnd_error.exr
//   pq: pq.png (10-bit codes in a 16-bit PNG, value = code × 64), simulated.exr, jnd_error.exr
//   sdr: display.png (8/16-bit drive levels), simulated.exr, jnd_error.exr
// report.json: {"profile", "kind", "width", "height", "jnd_error": {"mean","p99","max","worst_x","worst_y"},
//   "clipped_pixels", "extrapolated_pixels", "nonfinite_pixels", "seconds", "jnd_min", "jnd_max", "jnd_steps",
//   "warnings" (DisplayFrame::warnings), "files"}; dual-modulation adds "backlight", "factorization"
//   ("jnd-optimal" or "seetzen"; jnd-optimal adds "factorization_kept_seetzen"), "clipped_halo_pixels" and "clipped_backlight_dim_pixels"
#include "hdr/io/image_io.h"
#include "hdr/display/present.h"
#include "core/progress.h"
#include "hdr/display/screen_levels.h"

#include <filesystem>
#include <optional>
#include <string>

namespace hdrvr {

// The screen a frame was shown on (the viewer's output window), for report.json's "screen":
// {"name", "depth", "x", "y", "width", "height", "bits_reaching", "code_bits", "note", and where
// bits are lost "dither" and "jnd_error": {"nearest": {pixel, box}, "<dither>": {pixel, box}}}.
struct ScreenReport {
    std::string name, note;  // note: "8 of 10 bits reach this screen"
    int depth = 0, x = 0, y = 0, width = 0, height = 0, bits_reaching = 0, code_bits = 0;
    ScreenDither dither = ScreenDither::Ordered;
    std::optional<ScreenLevelError> nearest, dithered;
};

// Returns report.json's text. Creates `dir` if needed; throws Error naming the file it cannot write,
// Cancelled when `progress` ("write", counting the image files) returns false. pq.png carries cICP
// (BT.2020, PQ, full or narrow range as the profile says), mDCv (the profile's peak and black as the
// mastering display) and cLLi (pqLightLevels of the frame), and sBIT (the code's bits).
std::string writeDisplayFrame(const DisplayFrame& frame, const DisplayProfile& profile, const std::filesystem::path& dir,
                              const ProgressCallback& progress = {}, const ScreenReport* screen = nullptr);

// MaxCLL (the brightest pixel) and MaxFALL (the frame's mean), cd/m², of PQ code values as CTA-861.3
// defines them for a grey frame (every channel equal): decoded through the ST 2084 EOTF.
struct LightLevels {
    double max_cll = 0, max_fall = 0;
};
LightLevels pqLightLevels(const std::vector<std::uint16_t>& codes, int bits, bool narrowRange);

// The ancillary chunks of a PQ drive PNG under `profile` (cICP, mDCv, cLLi of `codes`).
std::vector<PngChunk> pqPngChunks(const std::vector<std::uint16_t>& codes, const DisplayProfile& profile);

}  // namespace hdrvr
