#include "hdr/display/screen_levels.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {

namespace {

// The 8 × 8 Bayer index matrix (0 … 63), built by the recursion M(2n) = [4M, 4M+2; 4M+3, 4M+1].
struct Bayer8 {
    int m[kDitherPeriod][kDitherPeriod]{};
    Bayer8() {
        m[0][0] = 0;
        for (int n = 1; n < kDitherPeriod; n *= 2)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const int v = 4 * m[y][x];
                    m[y][x] = v;
                    m[y][x + n] = v + 2;
                    m[y + n][x] = v + 3;
                    m[y + n][x + n] = v + 1;
                }
    }
};

void checkBits(int bits, const char* what) {
    if (bits < 1 || bits > 16)
        throw InputError(std::string(what) + " of " + std::to_string(bits) + " bits: expected 1 … 16");
}

}  // namespace

const char* toString(ScreenDither d) {
    switch (d) {
        case ScreenDither::Nearest: return "nearest";
        case ScreenDither::Ordered: return "ordered";
        case ScreenDither::OrderedTemporal: return "ordered-temporal";
    }
    return "nearest";
}

ScreenDither parseScreenDither(const std::string& name) {
    for (auto d : {ScreenDither::Nearest, ScreenDither::Ordered, ScreenDither::OrderedTemporal})
        if (name == toString(d)) return d;
    throw InputError("dither '" + name + "' is not one of nearest, ordered, ordered-temporal");
}

double codeOfScreenLevel(int level, int codeBits, int screenBits) {
    return double(level) * double((1 << codeBits) - 1) / double((1 << screenBits) - 1);
}

std::vector<std::uint16_t> toScreenLevels(const std::vector<std::uint16_t>& codes, int width, int height, int codeBits,
                                          int screenBits, ScreenDither dither, int frame) {
    checkBits(codeBits, "codes");
    checkBits(screenBits, "a screen");
    if (width < 0 || height < 0 || codes.size() != size_t(width) * size_t(height))
        throw InputError("screen levels: " + std::to_string(codes.size()) + " codes do not make a " + std::to_string(width) +
                         "x" + std::to_string(height) + " image");
    const int maxCode = (1 << codeBits) - 1, maxLevel = (1 << screenBits) - 1;
    std::vector<std::uint16_t> out(codes.size());
    if (screenBits >= codeBits) {
        for (size_t i = 0; i < codes.size(); ++i) {
            const std::uint32_t c = std::uint32_t(std::min<int>(codes[i], maxCode));
            std::uint32_t level = 0;
            for (int shift = screenBits - codeBits; shift > -codeBits; shift -= codeBits)
                level |= shift >= 0 ? c << shift : c >> -shift;
            out[i] = std::uint16_t(level);
        }
        return out;
    }
    static const Bayer8 bayer;
    // Exact integer arithmetic: v = code · maxLevel / maxCode in units of 1/(maxCode·64).
    const int ox = dither == ScreenDither::OrderedTemporal ? (3 * frame) & (kDitherPeriod - 1) : 0;
    const int oy = dither == ScreenDither::OrderedTemporal ? (5 * frame) & (kDitherPeriod - 1) : 0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const size_t i = size_t(y) * size_t(width) + size_t(x);
            const std::int64_t num = std::int64_t(std::min<int>(codes[i], maxCode)) * maxLevel;  // v · maxCode
            std::int64_t level;
            if (dither == ScreenDither::Nearest) {
                level = (2 * num + maxCode) / (2 * maxCode);  // round half up
            } else {
                // floor(v + (k + ½)/64) = floor((128·num + (2k + 1)·maxCode) / (128·maxCode))
                const int k = bayer.m[(y + oy) & (kDitherPeriod - 1)][(x + ox) & (kDitherPeriod - 1)];
                level = (128 * num + std::int64_t(2 * k + 1) * maxCode) / (128 * std::int64_t(maxCode));
            }
            out[i] = std::uint16_t(std::min<std::int64_t>(level, maxLevel));
        }
    return out;
}

ScreenLevelError screenLevelError(const std::vector<std::uint16_t>& codes, const std::vector<std::uint16_t>& levels, int width,
                                  int height, int codeBits, int screenBits, const std::function<double(double code)>& codeToCdM2) {
    checkBits(codeBits, "codes");
    checkBits(screenBits, "a screen");
    if (width <= 0 || height <= 0 || codes.size() != size_t(width) * size_t(height) || levels.size() != codes.size())
        throw InputError("screen level error: " + std::to_string(codes.size()) + " codes and " + std::to_string(levels.size()) +
                         " levels do not make a " + std::to_string(width) + "x" + std::to_string(height) + " image");
    const int maxCode = (1 << codeBits) - 1;
    Image wanted(width, height), shown(width, height);
    for (size_t i = 0; i < codes.size(); ++i) {
        wanted.data[i] = float(codeToCdM2(std::min<int>(codes[i], maxCode)));
        shown.data[i] = float(codeToCdM2(codeOfScreenLevel(levels[i], codeBits, screenBits)));
    }
    ScreenLevelError e;
    e.pixel = compareInJnd(shown, wanted);
    const int bw = (width + kDitherPeriod - 1) / kDitherPeriod, bh = (height + kDitherPeriod - 1) / kDitherPeriod;
    Image wantedBox(bw, bh), shownBox(bw, bh);
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            double sw = 0, ss = 0;
            int n = 0;
            for (int y = by * kDitherPeriod; y < std::min(height, (by + 1) * kDitherPeriod); ++y)
                for (int x = bx * kDitherPeriod; x < std::min(width, (bx + 1) * kDitherPeriod); ++x, ++n) {
                    sw += wanted.at(x, y);
                    ss += shown.at(x, y);
                }
            wantedBox.at(bx, by) = float(sw / n);
            shownBox.at(bx, by) = float(ss / n);
        }
    e.box = compareInJnd(shownBox, wantedBox);
    return e;
}

EncodedDrive encodeBacklight(const std::vector<std::uint16_t>& drive, int cols, int rows, int driveBits, BacklightEncoding encoding) {
    const int cap = capacityBits(encoding);
    if (driveBits < 1 || driveBits > cap)
        throw InputError(std::string("backlight encoding ") + toString(encoding) + " holds " + std::to_string(cap) + " bits, not " +
                         std::to_string(driveBits));
    if (cols < 0 || rows < 0 || drive.size() != size_t(cols) * size_t(rows))
        throw InputError("backlight encoding: " + std::to_string(drive.size()) + " drive values do not make a " + std::to_string(cols) +
                         "x" + std::to_string(rows) + " grid");
    EncodedDrive e;
    e.width = cols;
    e.height = rows;
    e.channels = encoding == BacklightEncoding::Rg16 ? 3 : 1;
    e.bits = encoding == BacklightEncoding::Grey10 ? 10 : 8;
    e.samples.resize(drive.size() * size_t(e.channels));
    const int shift = cap - driveBits, maxDrive = (1 << driveBits) - 1;
    for (size_t i = 0; i < drive.size(); ++i) {
        const std::uint32_t v = std::uint32_t(std::min<int>(drive[i], maxDrive)) << shift;
        if (e.channels == 1) {
            e.samples[i] = std::uint16_t(v);
        } else {
            e.samples[3 * i] = std::uint16_t(v >> 8);
            e.samples[3 * i + 1] = std::uint16_t(v & 0xff);
            e.samples[3 * i + 2] = 0;
        }
    }
    return e;
}

std::vector<std::uint16_t> decodeBacklight(const EncodedDrive& image, int driveBits, BacklightEncoding encoding) {
    const int shift = capacityBits(encoding) - driveBits;
    const size_t n = size_t(image.width) * size_t(image.height);
    std::vector<std::uint16_t> out(n);
    for (size_t i = 0; i < n && i * image.channels < image.samples.size(); ++i) {
        const std::uint32_t v = image.channels == 1 ? image.samples[i]
                                                    : (std::uint32_t(image.samples[3 * i]) << 8) | image.samples[3 * i + 1];
        out[i] = std::uint16_t(v >> std::max(shift, 0));
    }
    return out;
}

}  // namespace hdrvr
