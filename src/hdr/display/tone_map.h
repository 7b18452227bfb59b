#pragma once
// Showing an absolute-luminance image on an ordinary (sdr) display.
//  - toneMapLogLinear: the paper's §5 comparison, a log-linear operator with gamma as in HDRShop:
//    a linear scale set in f-stops (one stop doubles the luminance mapped to white), clipped, then
//    through the display's inverse response. Exposure 0 maps the image's highest finite luminance
//    to the display's white, so +2 and +4 stops reveal what is 4× and 16× darker (the paper's
//    photographs, 2 and 4 f-stops apart).
//  - jndRangeMap: maps the image's JND range linearly onto the display's JND range, so each JND of
//    the image's span gets an equal share of the display's JNDs (a perceptual counterpart).
#include "hdr/display/display_profile.h"
#include "core/image.h"

#include <cstdint>
#include <vector>

namespace hdrvr {

struct DriveImage {
    int width = 0, height = 0;
    int bits = 8;
    std::vector<std::uint16_t> ddl;  // drive levels 0 … 2^bits − 1
};

// Lowest and highest finite luminance of an image (cd/m²); {0, 0} when none is finite.
std::pair<double, double> finiteRange(const Image& luminance);

DriveImage toneMapLogLinear(const Image& luminance, const DisplayProfile& display, double exposureStops);

// The luminance (at the eye) that the JND-range mapping asks the display for, per pixel.
Image jndRangeMap(const Image& luminance, const DisplayProfile& display);

// Drive levels that reproduce luminance (cd/m² at the eye) on an sdr display, nearest in JND.
DriveImage driveSdr(const Image& luminanceAtEye, const DisplayProfile& display);
// What the sdr display shows for drive levels (forward model), cd/m² at the eye.
Image simulateSdr(const DriveImage& drive, const DisplayProfile& display);

// 8-bit preview (0 … 255) of a drive image, for PNG.
std::vector<std::uint8_t> to8bit(const DriveImage& d);

}  // namespace hdrvr
