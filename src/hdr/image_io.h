#pragma once
// Image files: float EXR (OpenEXR, full 32-bit channels, luminance unit in the header) and PNG
// (libpng, 8 or 16 bit). Part of hdrvr_hdr_io. Errors throw InputError (reading), OutputError (the
// file cannot be written: the system's reason) or Error (the encoder failed), each naming the file.
// Writers encode in memory and write through writeFileAtomically (hdr/output_set.h): an existing
// file is replaced only by a complete one, and a link there is replaced, never written through.
#include "hdr/image.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr {

struct ExrImage {
    Image luminance;  // cd/m², one channel
    // Chroma when the file had RGB: linear RGB as stored (3 channels), empty otherwise.
    Image rgb;
    bool hadY = false;
};

// Reads channel "Y" if present, else R, G, B (luminance = Rec. 709 / sRGB Y weights unless the
// header's chromaticities say otherwise). Values are scaled by the header's whiteLuminance when the
// file states one. Throws InputError naming the file on anything unreadable or empty.
ExrImage readExr(const std::filesystem::path& file);

// Writes a one-channel "Y" float EXR of luminance in cd/m² (whiteLuminance = 1: one unit is 1 cd/m²).
// With `rgb` (3 channels, same size) also writes R, G, B.
void writeExr(const std::filesystem::path& file, const Image& luminance, const Image* rgb = nullptr);

// 8-bit (values 0..255) or 16-bit (0..65535) grey or RGB PNG. `channels` 1 or 3.
void writePng8(const std::filesystem::path& file, int width, int height, int channels,
               const std::vector<std::uint8_t>& data);
void writePng16(const std::filesystem::path& file, int width, int height, int channels,
                const std::vector<std::uint16_t>& data);

}  // namespace hdrvr
