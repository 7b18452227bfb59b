#include "app/viewer/show_image.h"

#include "app/resources.h"
#include "app/viewer/display_image.h"
#include "app/viewer/output_window.h"

#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "hdr/io/profile_json.h"

#include <QApplication>

#include <algorithm>
#include <bit>
#include <cstdio>

namespace hdrvr::viewer {

DriveCodes driveCodesFromPng(const PngImage& png, int profileBits, const std::string& file) {
    DriveCodes d;
    d.width = png.width;
    d.height = png.height;
    const size_t n = size_t(png.width) * png.height;
    d.codes.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const size_t at = i * size_t(png.channels);
        if (png.channels == 3 && (png.samples[at] != png.samples[at + 1] || png.samples[at] != png.samples[at + 2]))
            throw InputError("--show '" + file + "': pixel " + std::to_string(i % png.width) + "," + std::to_string(i / png.width) +
                             " is not grey (a drive image has one value per pixel)");
        d.codes[i] = png.samples[at];
    }
    std::uint16_t top = 0, used = 0;
    for (auto v : d.codes) {
        top = std::max(top, v);
        used |= v;
    }
    if (png.bit_depth <= 8) {
        d.bits = 8;
        return d;
    }
    d.bits = png.significant_bits > 0 ? png.significant_bits
             : profileBits > 0       ? profileBits
                                     : 16 - (used ? std::countr_zero(used) : 8);
    d.bits = std::clamp(d.bits, 1, 16);
    // sBIT is written with the high-bit layout; without it, samples that fit in b bits are the values.
    if (d.bits < 16 && (png.significant_bits > 0 || top >= (1u << d.bits)))
        for (auto& v : d.codes) v = std::uint16_t(v >> (16 - d.bits));
    return d;
}

int runShow(const ShowOptions& o) {
    const PngImage png = readPng(o.file);
    int profileBits = 0;
    std::optional<DisplayProfile> profile;
    if (!o.profile.empty()) {
        profile = ProfileLibrary(app::displayFolders()).load(o.profile);
        profileBits = displayProcessor(*profile).driveBits(*profile);
    }
    DriveCodes d = driveCodesFromPng(png, profileBits, o.file);
    auto* w = new OutputWindow(OutputWindow::Content::Display);
    w->setAttribute(Qt::WA_DeleteOnClose);
    w->setWindowTitle(QString::fromStdString("hdrvr --show " + o.file));
    w->setDither(o.dither);
    w->showOn(outputScreen(o.screen));
    w->setCodes(std::move(d.codes), d.width, d.height, d.bits,
                profile ? driveLuminance(profile->kind(), *profile) : std::function<double(double)>());
    w->activateWindow();
    w->setFocus();
    std::printf("hdrvr-viewer: %s\n", w->screenNote().toUtf8().constData());
    std::fflush(stdout);
    return QApplication::exec();
}

}  // namespace hdrvr::viewer
