#include "app/viewer/display_image.h"

#include "hdr/tone_map.h"
#include "render/chroma.h"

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

QImage outputImage(const DisplayFrame& f) {
    if (f.width <= 0 || f.height <= 0 || f.panel_drive.size() != static_cast<size_t>(f.width) * f.height) return {};
    if (f.kind == DisplayKind::Pq) {
        QImage out(f.width, f.height, QImage::Format_RGB30);
        for (int y = 0; y < f.height; ++y) {
            auto* line = reinterpret_cast<quint32*>(out.scanLine(y));
            for (int x = 0; x < f.width; ++x) {
                const quint32 c = std::min<quint32>(f.panel_drive[static_cast<size_t>(y) * f.width + x], 1023);
                line[x] = 0xC0000000u | (c << 20) | (c << 10) | c;  // 2-bit alpha, 10-bit R, G, B
            }
        }
        return out;
    }
    std::uint16_t top = 255;
    for (auto v : f.panel_drive) top = std::max(top, v);
    const double scale = top > 255 ? 255.0 / double((1 << int(std::ceil(std::log2(double(top) + 1)))) - 1) : 1.0;
    QImage out(f.width, f.height, QImage::Format_Grayscale8);
    for (int y = 0; y < f.height; ++y) {
        auto* line = out.scanLine(y);
        for (int x = 0; x < f.width; ++x)
            line[x] = static_cast<uchar>(std::lround(f.panel_drive[static_cast<size_t>(y) * f.width + x] * scale));
    }
    return out;
}

QImage backlightImage(const DisplayFrame& f, int driveBits) {
    if (f.backlight_cols <= 0 || f.backlight_rows <= 0) return {};
    const double scale = 255.0 / double((1 << driveBits) - 1);
    QImage out(f.backlight_cols, f.backlight_rows, QImage::Format_Grayscale8);
    for (int y = 0; y < f.backlight_rows; ++y)
        for (int x = 0; x < f.backlight_cols; ++x)
            out.scanLine(y)[x] = static_cast<uchar>(
                std::clamp(std::lround(f.backlight_drive[static_cast<size_t>(y) * f.backlight_cols + x] * scale), 0L, 255L));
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
