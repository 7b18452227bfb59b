#include "render/chroma.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace hdrvr {

namespace {
// CIE 1976 L*a*b* (CIE 15:2004 §8.2.1), white D65 (Xn, Zn relative to Yn = 1).
constexpr double kXn = 0.95047, kZn = 1.08883;
constexpr double kDelta = 6.0 / 29.0;
double fInv(double t) { return t > kDelta ? t * t * t : 3 * kDelta * kDelta * (t - 4.0 / 29.0); }
double f(double t) { return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3 * kDelta * kDelta) + 4.0 / 29.0; }
}  // namespace

Image labChromaToLinearRgb(const Image& Y, const Image& a, const Image& b, double white, size_t* clipped) {
    if (a.width != Y.width || a.height != Y.height || b.width != Y.width || b.height != Y.height)
        throw Error("chroma: a*/b* images do not match the luminance image's size");
    if (!(white > 0)) throw Error("chroma: white " + std::to_string(white) + " cd/m²; expected > 0");
    Image rgb(Y.width, Y.height, 3);
    size_t nClipped = 0;
    for (size_t i = 0; i < Y.pixels(); ++i) {
        const double y = std::max(0.0, double(Y.data[i])) / white;  // Y/Yn
        const double fy = f(y);
        const double X = kXn * fInv(fy + a.data[i] / 500.0);
        const double Z = kZn * fInv(fy - b.data[i] / 200.0);
        // XYZ → linear sRGB (IEC 61966-2-1), then back to cd/m².
        double r = 3.2404542 * X - 1.5371385 * y - 0.4985314 * Z;
        double g = -0.9692660 * X + 1.8760108 * y + 0.0415560 * Z;
        double bl = 0.0556434 * X - 0.2040259 * y + 1.0572252 * Z;
        if (r < 0 || g < 0 || bl < 0) ++nClipped;
        rgb.data[3 * i + 0] = static_cast<float>(std::max(0.0, r) * white);
        rgb.data[3 * i + 1] = static_cast<float>(std::max(0.0, g) * white);
        rgb.data[3 * i + 2] = static_cast<float>(std::max(0.0, bl) * white);
    }
    if (clipped) *clipped = nClipped;
    return rgb;
}

}  // namespace hdrvr
