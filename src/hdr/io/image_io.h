#pragma once
// Image files: float EXR (OpenEXR, full 32-bit channels, luminance unit in the header) and PNG
// (libpng, 8 or 16 bit). Part of hdrvr_hdr_io. Errors throw InputError (reading), OutputError (the
// file cannot be written: the system's reason, or the encoder failed) or Error (an image the writer
// was handed that no file can hold), each naming the file.
// Writers encode in memory and write through writeFileAtomically (hdr/output_set.h): an existing
// file is replaced only by a complete one, and a link there is replaced, never written through.
#include "hdr/display/display_profile.h"
#include "core/image.h"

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

// A PNG chunk: its four-letter type and its data (without length and CRC).
struct PngChunk {
    std::string type;
    std::vector<std::uint8_t> data;
};

// What a 16-bit drive PNG says besides its samples. `significant_bits` (sBIT, 1 … 16, 0 for none):
// how many bits the samples carry. `ancillary`: chunks written before IDAT as they are (libpng
// 1.6.39 has no API for the PNG 3rd edition's cICP, mDCv and cLLi), each with its CRC.
struct PngExtras {
    int significant_bits = 0;
    std::vector<PngChunk> ancillary;
};

// 8-bit (values 0..255) or 16-bit (0..65535) grey or RGB PNG. `channels` 1 or 3.
void writePng8(const std::filesystem::path& file, int width, int height, int channels,
               const std::vector<std::uint8_t>& data);
void writePng16(const std::filesystem::path& file, int width, int height, int channels,
                const std::vector<std::uint16_t>& data, const PngExtras& extras = {});

// An 8- or 16-bit grey or RGB PNG as read (palette and grey below 8 bits widened to 8, alpha
// dropped): samples row-major, `channels` per pixel, sBIT's bits when present (0 otherwise).
// Throws InputError naming the file on anything unreadable.
struct PngImage {
    int width = 0, height = 0, channels = 1, bit_depth = 8, significant_bits = 0;
    std::vector<std::uint16_t> samples;
};
PngImage readPng(const std::filesystem::path& file);

// Every chunk of a PNG file in order, each CRC checked. Throws InputError naming the file and the
// chunk when the signature, a length or a CRC is wrong.
std::vector<PngChunk> readPngChunks(const std::filesystem::path& file);

// The PNG 3rd edition's HDR chunks. cICP: colour primaries, transfer function, matrix coefficients
// (ITU-T H.273 code points; 9, 16, 0 for BT.2020 PQ RGB) and the full-range flag. mDCv: the
// mastering display's primaries and white (CIE xy in units of 0.00002, red, green, blue, white) and
// its maximum and minimum luminance (units of 0.0001 cd/m²). cLLi: MaxCLL and MaxFALL (units of
// 0.0001 cd/m²). All big-endian.
PngChunk pngCicpChunk(int primaries, int transfer, int matrix, bool fullRange);
PngChunk pngMdcvChunk(Chromaticity red, Chromaticity green, Chromaticity blue, Chromaticity white, double maxCdM2, double minCdM2);
PngChunk pngClliChunk(double maxCllCdM2, double maxFallCdM2);

}  // namespace hdrvr
