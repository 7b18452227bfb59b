#include "app/viewer/display_image.h"

#include "hdr/display/display_processor.h"
#include "hdr/display/tone_map.h"
#include "render/chroma.h"

#include <QObject>
#include <QScreen>

#include <algorithm>
#include <cmath>

namespace hdrvr::viewer {

const char* toString(ToneMap t) { return t == ToneMap::LogLinear ? "log-linear" : "jnd-range"; }

QImage previewImage(const Image& lum, const Image& aStar, const Image& bStar, const DisplayProfile& screen,
                    ToneMap toneMap, double exposureStops) {
    if (lum.empty()) return {};
    const DriveImage drive = toneMap == ToneMap::LogLinear ? toneMapLogLinear(lum, screen, exposureStops)
                                                           : driveSdr(jndRangeMap(lum, screen), screen);
    QImage out(lum.width, lum.height, QImage::Format_RGB32);
    const bool chroma = !aStar.empty() && aStar.pixels() == lum.pixels() && bStar.pixels() == lum.pixels();
    Image rgb;
    if (chroma) rgb = labChromaToLinearRgb(lum, aStar, bStar, finiteRange(lum).second);
    const double maxDdl = double((1 << drive.bits) - 1);
    for (int y = 0; y < lum.height; ++y) {
        auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
        for (int x = 0; x < lum.width; ++x) {
            const size_t i = static_cast<size_t>(y) * lum.width + x;
            const double ddl = drive.ddl[i];
            if (!chroma) {
                const int g = static_cast<int>(std::lround(ddl * 255.0 / maxDdl));
                line[x] = qRgb(g, g, g);
                continue;
            }
            // Keep the tone-mapped luminance, take the hue from the chroma: relative output per channel
            // = panelOutput(ddl) · (channel / Y), clipped, back through the inverse response.
            const double rel = screen.panelOutput(ddl);
            const double Y = std::max(double(lum.data[i]), 1e-9);
            int c[3];
            for (int k = 0; k < 3; ++k) {
                const double r = std::clamp(rel * rgb.data[i * 3 + k] / Y, 0.0, 1.0);
                c[k] = static_cast<int>(std::lround(screen.panelDrive(r) * 255.0 / maxDdl));
            }
            line[x] = qRgb(c[0], c[1], c[2]);
        }
    }
    return out;
}

int screenBitsPerChannel(const QScreen* screen) {
    if (!screen) return 8;
    return std::clamp(screen->depth() / 3, 1, 10);
}

QString bitsReachingNote(int codeBits, int screenBits) {
    return QObject::tr("%1 of %2 bits reach this screen").arg(std::min(codeBits, screenBits)).arg(codeBits);
}

int screenImageBits(int codeBits, int screenBits) { return codeBits > 8 && screenBits >= 10 ? 10 : 8; }

QImage screenImage(const std::vector<std::uint16_t>& codes, int width, int height, int codeBits, int screenBits,
                   ScreenDither dither, int frame) {
    if (width <= 0 || height <= 0 || codes.size() != size_t(width) * size_t(height) || codeBits < 1 || codeBits > 16) return {};
    const int bits = screenImageBits(codeBits, screenBits);
    // Codes of 8 bits or fewer go as they are (widened only when fewer than 8).
    const std::vector<std::uint16_t> levels =
        codeBits == 8 ? codes : toScreenLevels(codes, width, height, codeBits, bits, dither, frame);
    if (bits == 8) {
        QImage out(width, height, QImage::Format_Grayscale8);
        for (int y = 0; y < height; ++y) {
            auto* line = out.scanLine(y);
            for (int x = 0; x < width; ++x) line[x] = uchar(std::min<int>(levels[size_t(y) * width + x], 255));
        }
        return out;
    }
    QImage out(width, height, QImage::Format_RGB30);
    for (int y = 0; y < height; ++y) {
        auto* line = reinterpret_cast<quint32*>(out.scanLine(y));
        for (int x = 0; x < width; ++x) {
            const quint32 c = std::min<quint32>(levels[size_t(y) * width + x], 1023);
            line[x] = 0xC0000000u | (c << 20) | (c << 10) | c;  // 2-bit alpha, 10-bit R, G, B
        }
    }
    return out;
}

std::function<double(double)> driveLuminance(DisplayKind kind, const DisplayProfile& profile) {
    return displayProcessor(kind).driveLuminance(profile);
}

int driveBits(const DisplayFrame& f, const DisplayProfile& profile) { return displayProcessor(f.kind).driveBits(profile); }

QImage outputImage(const DisplayFrame& f, const DisplayProfile& profile, int screenBits, ScreenDither dither, int frameIndex) {
    if (f.width <= 0 || f.height <= 0 || f.panel_drive.size() != static_cast<size_t>(f.width) * f.height) return {};
    return screenImage(f.panel_drive, f.width, f.height, driveBits(f, profile), screenBits, dither, frameIndex);
}

QImage backlightImage(const DisplayFrame& f, const Backlight& b, int screenBits) {
    if (f.backlight_cols <= 0 || f.backlight_rows <= 0) return {};
    const EncodedDrive e = encodeBacklight(f.backlight_drive, f.backlight_cols, f.backlight_rows, b.drive_bits, b.encoding);
    if (e.channels == 1) return screenImage(e.samples, e.width, e.height, e.bits, screenBits, ScreenDither::Nearest);
    QImage out(e.width, e.height, QImage::Format_RGB32);
    for (int y = 0; y < e.height; ++y) {
        auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
        for (int x = 0; x < e.width; ++x) {
            const std::uint16_t* px = e.samples.data() + (size_t(y) * e.width + x) * 3;
            line[x] = qRgb(px[0], px[1], px[2]);
        }
    }
    return out;
}

int nearestGrey8(int ddl, int maxDdl) {
    if (maxDdl <= 0) return 0;
    return int(std::clamp(std::lround(double(ddl) * 255.0 / maxDdl), 0L, 255L));
}

QImage ddlGreyImage(const std::vector<std::uint16_t>& ddl, int width, int height, int maxDdl) {
    if (maxDdl < 1 || width <= 0 || height <= 0 || ddl.size() != static_cast<size_t>(width) * height) return {};
    std::vector<uchar> grey(size_t(maxDdl) + 1);  // one lookup per level, not per pixel
    for (int d = 0; d <= maxDdl; ++d) grey[size_t(d)] = uchar(nearestGrey8(d, maxDdl));
    QImage out(width, height, QImage::Format_Grayscale8);
    for (int y = 0; y < height; ++y) {
        auto* line = out.scanLine(y);
        for (int x = 0; x < width; ++x) line[x] = grey[std::min<size_t>(ddl[size_t(y) * width + x], size_t(maxDdl))];
    }
    return out;
}

double meanGrey(const QImage& image) {
    if (image.isNull()) return 0;
    const QImage img = image.convertToFormat(QImage::Format_RGB32);
    double sum = 0;
    for (int y = 0; y < img.height(); ++y) {
        const auto* line = reinterpret_cast<const QRgb*>(img.constScanLine(y));
        for (int x = 0; x < img.width(); ++x) sum += (qRed(line[x]) + qGreen(line[x]) + qBlue(line[x])) / 3.0;
    }
    return sum / double(img.width() * img.height());
}

}  // namespace hdrvr::viewer
