#pragma once
// Turning the renderer's absolute luminance into pixels for the ordinary screen the workstation runs
// on (the "preview screen", an sdr DisplayProfile such as lcd-desktop-300), and the display-profile
// outputs into pixels for the full-screen output window.
#include "hdr/display/display_profile.h"
#include "core/image.h"
#include "hdr/display/present.h"
#include "hdr/display/screen_levels.h"

#include <QImage>
#include <QString>

#include <cstdint>
#include <functional>
#include <vector>

class QScreen;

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

// Bits per colour channel that reach `screen`: 10 on a depth-30 X screen, 8 on depth 24 (depth / 3,
// at most 10 and at least 1; 8 when there is no screen).
int screenBitsPerChannel(const QScreen* screen);
// "10 of 10 bits reach this screen", "8 of 10 bits reach this screen".
QString bitsReachingNote(int codeBits, int screenBits);

// Drive codes (width × height, 0 … 2^codeBits − 1) as the image a window on a screen with
// `screenBits` per channel paints, grey in every channel: codes of 8 bits or fewer as Grayscale8
// (the server widens them exactly); more bits on a 10-bit screen as Format_RGB30 (10-bit codes
// unchanged, more bits brought to 10 through `dither`); more bits on an 8-bit screen as Grayscale8
// through `dither` (hdr/screen_levels.h). `frame` moves an ordered-temporal dither. Null when the
// sizes do not match.
QImage screenImage(const std::vector<std::uint16_t>& codes, int width, int height, int codeBits, int screenBits,
                   ScreenDither dither, int frame = 0);
// The levels screenImage puts in each pixel (0 … 2^min(…) − 1), for reports and tests: 8 bits
// where it paints Grayscale8, 10 where it paints Format_RGB30.
int screenImageBits(int codeBits, int screenBits);

// Bits of a frame's drive image under its profile: pq → pq.bits, sdr and dual-modulation panel → panel.bits.
int driveBits(const DisplayFrame& frame, const DisplayProfile& profile);

// The light a drive code stands for, cd/m², to judge what a screen with fewer bits does to it:
// pq → the ST 2084 EOTF of the code (the profile's range and bits); sdr and a dual-modulation panel
// → black + panel output · (peak − black) + ambient (the panel at full backlight).
std::function<double(double code)> driveLuminance(DisplayKind kind, const DisplayProfile& profile);

// What the output window shows for a display frame: dual modulation → the panel drive image;
// pq → the code values; sdr → the drive levels; all through screenImage for a screen of `screenBits`.
QImage outputImage(const DisplayFrame& frame, const DisplayProfile& profile, int screenBits = 10,
                   ScreenDither dither = ScreenDither::Ordered, int frameIndex = 0);
// The backlight drive values of a dual-modulation frame (cols × rows) in the backlight's encoding
// (hdr/screen_levels.h encodeBacklight): grey8 as Grayscale8, grey10 through screenImage for a
// screen of `screenBits`, rg16 as RGB (red the high byte, green the low byte, blue 0).
QImage backlightImage(const DisplayFrame& frame, const Backlight& backlight, int screenBits = 10);

// The 8-bit grey an ordinary desktop shows for driving level `ddl` of a display with levels
// 0 … maxDdl: round(ddl · 255 / maxDdl) (the nearest 8-bit value; exact for maxDdl 255).
int nearestGrey8(int ddl, int maxDdl);
// A width × height image of driving levels (row-major, 0 … maxDdl, e.g. a TG18-LN pattern) as 8-bit
// grey through nearestGrey8 (levels above maxDdl as 255). Empty when the sizes do not match or maxDdl < 1.
QImage ddlGreyImage(const std::vector<std::uint16_t>& ddl, int width, int height, int maxDdl);

// Mean of the grey level (0 … 255, the average of R, G, B) over an image: what tests compare.
double meanGrey(const QImage& image);

}  // namespace hdrvr::viewer
