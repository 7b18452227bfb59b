#pragma once
// `hdrvr-viewer --show FILE.png`: a drive image full screen, 1:1, through the output window's path
// (a window at the screen's own depth), until Esc — for QA patterns and for tests that read the
// screen back.
#include "hdr/io/image_io.h"
#include "hdr/display/screen_levels.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hdrvr::viewer {

// Grey drive codes read from a PNG.
struct DriveCodes {
    int width = 0, height = 0, bits = 8;
    std::vector<std::uint16_t> codes;
};

// The codes of a grey drive PNG. Its bits b: sBIT, else `profileBits` (> 0), else 8 for an 8-bit PNG
// and, for a 16-bit one, 16 less the low bits no sample uses. A 16-bit sample holds its code in the
// high bits (sample = code · 2^(16 − b), as `present` writes pq.png with sBIT) when the file has
// sBIT or any sample reaches 2^b, otherwise as it is (as panel.png and backlight.png store drive
// values). Throws InputError
// naming `file` for a colour PNG whose channels differ.
DriveCodes driveCodesFromPng(const PngImage& png, int profileBits, const std::string& file);

struct ShowOptions {
    std::string file;     // the PNG
    std::string profile;  // name or .json; empty: none
    int screen = -1;      // QGuiApplication::screens() index; −1: the last
    ScreenDither dither = ScreenDither::Ordered;
};
// Shows the image and runs the event loop until the window closes (Esc); 0 then. Throws InputError
// for an unreadable file or profile.
int runShow(const ShowOptions& options);

}  // namespace hdrvr::viewer
