#include "hdr/calibration/backlight_psf_fit.h"

#include "core/error.h"
#include "core/format_number.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hdrvr {
BacklightPsfFit fitBacklightPsf(const Image& img, double spacingPx, double radialStep, double maxRadius) {
    const std::string who = "backlight PSF capture";
    if (img.empty() || img.width < 8 || img.height < 8)
        throw InputError(who + ": " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                         " pixels; expected at least 8x8");
    if (!(spacingPx > 0 && std::isfinite(spacingPx)))
        throw InputError(who + ": LED spacing " + formatNumber(spacingPx) + " px is not a positive number of pixels");
    if (!(radialStep > 0) || !(maxRadius > radialStep))
        throw InputError(who + ": radial step " + formatNumber(radialStep) + " / max radius " + formatNumber(maxRadius) +
                         " spacings; expected 0 < step < max radius");
    const int W = img.width, H = img.height;
    const auto v = [&](int x, int y) { return double(img.at(x, y, 0)); };
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            if (!std::isfinite(v(x, y)) || v(x, y) < 0)
                throw InputError(who + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is " +
                                 formatNumber(v(x, y)) + "; expected a finite luminance >= 0 cd/m²");
    BacklightPsfFit fit;
    fit.radialStep = radialStep;
    // Background: median of a 2-pixel border.
    std::vector<double> border;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            if (x < 2 || y < 2 || x >= W - 2 || y >= H - 2) border.push_back(v(x, y));
    std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
    fit.background_cd_m2 = border[border.size() / 2];
    // Brightest 3×3 mean: robust to a hot pixel.
    double best = -1;
    int bx = 0, by = 0;
    for (int y = 1; y < H - 1; ++y)
        for (int x = 1; x < W - 1; ++x) {
            double s = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) s += v(x + dx, y + dy);
            if (s > best) best = s, bx = x, by = y;
        }
    if (!(best / 9 > fit.background_cd_m2 * 1.05 + 1e-12))
        throw InputError(who + ": brightest spot " + formatNumber(best / 9) + " cd/m² is not above the border's " +
                         formatNumber(fit.background_cd_m2) + " cd/m²; expected one lit LED");
    // Centroid of the light above background within two spacings of the current estimate, iterated
    // until it settles (a window off-centre biases the centroid towards itself; iterating removes it).
    double cx = bx, cy = by;
    for (int it = 0; it < 50; ++it) {
        double sw = 0, sx = 0, sy = 0;
        const double R = 2.0 * spacingPx;
        for (int y = std::max(0, int(cy - R)); y <= std::min(H - 1, int(cy + R)); ++y)
            for (int x = std::max(0, int(cx - R)); x <= std::min(W - 1, int(cx + R)); ++x) {
                if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > R * R) continue;
                const double w = std::max(0.0, v(x, y) - fit.background_cd_m2);
                sw += w, sx += w * x, sy += w * y;
            }
        if (!(sw > 0)) break;
        const double nx = sx / sw, ny = sy / sw;
        const bool settled = std::abs(nx - cx) < 1e-4 && std::abs(ny - cy) < 1e-4;
        cx = nx, cy = ny;
        if (settled) break;
    }
    fit.centreX = cx, fit.centreY = cy;
    // Samples within maxRadius: (r in spacings, light above background).
    std::vector<std::pair<double, double>> samples;
    const double Rpx = maxRadius * spacingPx;
    for (int y = std::max(0, int(cy - Rpx)); y <= std::min(H - 1, int(cy + Rpx) + 1); ++y)
        for (int x = std::max(0, int(cx - Rpx)); x <= std::min(W - 1, int(cx + Rpx) + 1); ++x) {
            const double r = std::hypot(x - cx, y - cy) / spacingPx;
            if (r <= maxRadius) samples.emplace_back(r, v(x, y) - fit.background_cd_m2);
        }
    // Radial profile: bin i holds r in [(i − ½)·step, (i + ½)·step).
    const int bins = int(std::floor(maxRadius / radialStep + 0.5)) + 1;
    std::vector<double> sum(bins, 0.0);
    std::vector<int> count(bins, 0);
    for (const auto& [r, y] : samples) {
        const int i = int(std::floor(r / radialStep + 0.5));
        if (i < bins) sum[i] += y, ++count[i];
    }
    // Gaussian A·exp(−r²/2σ²): for each σ the best A is closed-form; σ by golden-section search on the
    // sum of squared residuals (unimodal for a single blob).
    const auto cost = [&](double sigma, double* amplitude) {
        double sgy = 0, sgg = 0;
        for (const auto& [r, y] : samples) {
            const double g = std::exp(-0.5 * r * r / (sigma * sigma));
            sgy += g * y, sgg += g * g;
        }
        const double A = sgg > 0 ? sgy / sgg : 0;
        double e = 0;
        for (const auto& [r, y] : samples) {
            const double d = y - A * std::exp(-0.5 * r * r / (sigma * sigma));
            e += d * d;
        }
        if (amplitude) *amplitude = A;
        return e;
    };
    double a = 0.02, b = maxRadius;
    const double phi = 0.5 * (std::sqrt(5.0) - 1);
    double c = b - phi * (b - a), d = a + phi * (b - a), fc = cost(c, nullptr), fd = cost(d, nullptr);
    for (int it = 0; it < 80 && b - a > 1e-7; ++it) {
        if (fc < fd) b = d, d = c, fd = fc, c = b - phi * (b - a), fc = cost(c, nullptr);
        else a = c, c = d, fc = fd, d = a + phi * (b - a), fd = cost(d, nullptr);
    }
    fit.sigma = 0.5 * (a + b);
    const double e = cost(fit.sigma, &fit.peak_cd_m2);
    fit.rmsResidual = fit.peak_cd_m2 > 0 ? std::sqrt(e / double(samples.size())) / fit.peak_cd_m2 : 0;
    // Normalise the profile to the centre; bin 0 holds the few pixels nearest the centroid, so use the
    // fitted amplitude where bin 0 is empty.
    const double centre = count[0] > 0 ? sum[0] / count[0] : fit.peak_cd_m2;
    for (int i = 0; i < bins; ++i)
        fit.radial.push_back(count[i] > 0 && centre > 0 ? std::max(0.0, sum[i] / count[i] / centre) : 0.0);
    return fit;
}

}  // namespace hdrvr
