#pragma once
// Drive codes onto a screen that takes a given number of bits per channel: the last step before the
// window system. A 10-bit PQ frame reaches a depth-30 X screen code for code; on a depth-24 screen
// only 8 of its 10 bits can arrive, and how the two lost bits are spent decides whether the ramp
// bands (about four JNDs a step at 100 cd/m² for 8-bit PQ).
//
//   nearest:          each code to the nearest screen level (what a plain format conversion does);
//                     the error is up to half a screen step on every pixel, in flat bands.
//   ordered:          8 × 8 Bayer ordered dither: level = floor(v + t(x, y)), v the code in screen
//                     steps, t the Bayer threshold (k + ½)/64. Each pixel is one of the two levels
//                     around v; the mean over the 8 × 8 cell is v to within 1/64 of a step.
//   ordered-temporal: the same matrix shifted by (3·frame, 5·frame) mod 8, so that successive frames
//                     put the upper level on other pixels and the pattern averages in time as well.
// Where the screen has as many bits as the codes or more, every mode is the identity (codes with
// fewer bits are widened as the X server widens a channel, by repeating its bits: 8 → 10 is
// code · 4 + code / 64).
#include "hdr/display/display_profile.h"
#include "core/image.h"
#include "hdr/perception/jnd_error.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hdrvr {

enum class ScreenDither { Nearest, Ordered, OrderedTemporal };
const char* toString(ScreenDither d);  // "nearest", "ordered", "ordered-temporal"
// Throws InputError naming the value and the accepted names.
ScreenDither parseScreenDither(const std::string& name);

// Side of the ordered-dither cell (and of the boxes screenLevelError averages over).
inline constexpr int kDitherPeriod = 8;

// `codes` (row-major width × height, 0 … 2^codeBits − 1; larger values clamp) as screen levels
// 0 … 2^screenBits − 1. Bits 1 … 16. Throws InputError when the sizes or bits do not fit.
std::vector<std::uint16_t> toScreenLevels(const std::vector<std::uint16_t>& codes, int width, int height, int codeBits,
                                          int screenBits, ScreenDither dither, int frame = 0);

// The code a screen level stands for (the level's light, expressed in the code's steps):
// level · (2^codeBits − 1) / (2^screenBits − 1).
double codeOfScreenLevel(int level, int codeBits, int screenBits);

// How far what the screen shows is from what the codes asked for, in JND (compareInJnd on
// luminance through `codeToCdM2`, e.g. the PQ EOTF): per pixel, and for the mean luminance of each
// kDitherPeriod² box (what the eye integrates at a reading distance, where a dither cell is below
// the acuity limit). Truncation or rounding errs on both alike; a dither errs per pixel and not
// per box.
struct ScreenLevelError {
    JndErrorStats pixel, box;
};
ScreenLevelError screenLevelError(const std::vector<std::uint16_t>& codes, const std::vector<std::uint16_t>& levels, int width,
                                  int height, int codeBits, int screenBits, const std::function<double(double code)>& codeToCdM2);

// A backlight drive image in its profile's encoding (display_profile.h BacklightEncoding), as the
// window that feeds the controller paints it: channels 1 (grey8: 0 … 255, grey10: 0 … 1023) or 3
// (rg16: 8-bit red, green, blue), row-major. Every encoding holds the drive value left-aligned in
// its bits (v · 2^(capacity − drive_bits)), so a controller reads it as it reads a wider drive.
struct EncodedDrive {
    int width = 0, height = 0, channels = 1, bits = 8;  // bits per channel
    std::vector<std::uint16_t> samples;
};
// Throws InputError when the sizes do not match or drive_bits exceeds what the encoding holds.
EncodedDrive encodeBacklight(const std::vector<std::uint16_t>& drive, int cols, int rows, int driveBits, BacklightEncoding encoding);
// What a controller reading the encoding recovers: the drive values (drive_bits each).
std::vector<std::uint16_t> decodeBacklight(const EncodedDrive& image, int driveBits, BacklightEncoding encoding);

}  // namespace hdrvr
