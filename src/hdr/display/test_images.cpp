#include "hdr/display/test_images.h"

#include "core/error.h"

#include <cmath>
#include <numbers>

namespace hdrvr {
namespace {

constexpr double kLo = 0.06, kHi = 2600.0;

float smooth(double u, double v) {
    // Log ramp in u with a ±0.3-decade vertical wave and two Gaussian highlights.
    const double logL = std::log10(kLo) + u * (std::log10(kHi) - std::log10(kLo)) +
                        0.3 * std::sin(2 * std::numbers::pi * v * 1.5);
    double L = std::pow(10.0, logL);
    const auto blob = [&](double cx, double cy, double r, double amp) {
        const double d2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / (r * r);
        return amp * std::exp(-d2);
    };
    L += blob(0.25, 0.4, 0.08, 800) + blob(0.6, 0.7, 0.12, 300);
    return static_cast<float>(std::min(L, kHi));
}

float edges(double u, double v, int x, int y) {
    if (u < 0.33) return (u > 0.12 && u < 0.2) ? float(kHi) : float(kLo);   // a bright bar on black
    if (u < 0.66) return (((x / 16) + (y / 16)) % 2) ? float(kHi) : float(kLo);  // checkerboard
    return (y % 6 < 2 && v > 0.2 && v < 0.8) ? 900.0f : 2.0f;                 // fine lines
}

}  // namespace

std::vector<std::string> syntheticTestImageNames() { return {"default", "smooth", "edges"}; }

Image syntheticTestImage(const std::string& name, int w, int h) {
    if (name != "default" && name != "smooth" && name != "edges")
        throw InputError("test image '" + name + "' is unknown; known: default, smooth, edges");
    if (w < 1 || h < 1) throw InputError("test image size " + std::to_string(w) + "x" + std::to_string(h) + " is not at least 1x1");
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y) {
        const double v = h > 1 ? double(y) / (h - 1) : 0.5;
        for (int x = 0; x < w; ++x) {
            const double u = w > 1 ? double(x) / (w - 1) : 0.5;
            float L;
            if (name == "smooth") L = smooth(u, v);
            else if (name == "edges") L = edges(u, v, x, y);
            else L = v < 2.0 / 3.0 ? smooth(u, v * 1.5) : edges(u, (v - 2.0 / 3.0) * 3, x, y);
            img.at(x, y) = L;
        }
    }
    return img;
}

}  // namespace hdrvr
