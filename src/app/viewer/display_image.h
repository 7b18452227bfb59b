#pragma once
// Turning the renderer's absolute luminance into pixels for the ordinary screen the workstation runs
// on (the "preview screen", an sdr DisplayProfile such as lcd-desktop-300), and the display-profile
// outputs into pixels for the full-screen output window.
#include "hdr/display_profile.h"
#include "hdr/image.h"
#include "hdr/present.h"

#include <QImage>

#include <cstdint>
#include <vector>

namespace hdrvr::viewer {

enum class ToneMap {
    LogLinear,  // hdr/tone_map.h toneMapLogLinear, exposure in f-stops (paper §5)
    JndRange,   // hdr/tone_map.h jndRangeMap: the image's JND range onto the screen's
};
const char* toString(ToneMap t);  // "log-linear", "jnd-range"

// 8-bit RGB image of `luminance` (cd/m²) on the preview screen `screen` (an sdr profile). With a*/b*
// (same size, or empty) the hue is kept: linear RGB/Y from labChromaToLinearRgb scales the
// tone-mapped relative output per channel. `exposureStops` applies to LogLinear only.
QImage previewImage(const Image& luminance, const Image& aStar, const Image& bStar, const DisplayProfile& screen,
                    ToneMap toneMap, double exposureStops);

// What the output window shows for a display frame: dual modulation → the panel drive image (8-bit
// DDLs as grey); pq → the code values in a 10-bit-per-channel QImage (Format_RGB30, exact codes);
// sdr → the drive levels as grey (scaled to 8 bits when the panel has more).
QImage outputImage(const DisplayFrame& frame);
// The backlight drive values of a dual-modulation frame as a grey image (cols × rows), scaled to 8 bits.
QImage backlightImage(const DisplayFrame& frame, int driveBits);

// The 8-bit grey an ordinary desktop shows for driving level `ddl` of a display with levels
// 0 … maxDdl: round(ddl · 255 / maxDdl) (the nearest 8-bit value; exact for maxDdl 255).
int nearestGrey8(int ddl, int maxDdl);
// A width × height image of driving levels (row-major, 0 … maxDdl, e.g. a TG18-LN pattern) as 8-bit
// grey through nearestGrey8 (levels above maxDdl as 255). Empty when the sizes do not match or maxDdl < 1.
QImage ddlGreyImage(const std::vector<std::uint16_t>& ddl, int width, int height, int maxDdl);

// Mean of the grey level (0 … 255, the average of R, G, B) over an image: what tests compare.
double meanGrey(const QImage& image);

}  // namespace hdrvr::viewer
