// Backlight PSF fit on synthetic captures of one lit LED.
#include "hdr/calibration/backlight_psf_fit.h"

#include "hdr/calibration/calibration.h"
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "hdr/io/profile_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <unistd.h>

using namespace hdrvr;

namespace {
// A capture W×H of one LED at (cx, cy), `spacing` px between LEDs, profile f(r in spacings) × peak,
// over a background, with ±`noise` (relative to peak) deterministic pseudo-random noise.
Image capture(int W, int H, double cx, double cy, double spacing, const std::function<double(double)>& f, double peak,
              double background, double noise) {
    Image img(W, H, 1);
    unsigned s = 12345;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            s = s * 1664525u + 1013904223u;
            const double u = (s >> 8) / double(1 << 24) * 2 - 1;
            const double r = std::hypot(x - cx, y - cy) / spacing;
            img.at(x, y) = float(std::max(0.0, background + peak * f(r) + noise * peak * u));
        }
    return img;
}
}  // namespace

// Tolerances: sigma within 1 % and the centre within 0.1 px with 1 % noise; the measured radial profile
// within 0.02 (of the centre's 1) of the truth.
TEST(BacklightPsfFit, RecoversAGaussianLed) {
    const double sigma = 1.3;
    const auto g = [&](double r) { return std::exp(-0.5 * r * r / (sigma * sigma)); };
    const Image img = capture(241, 221, 117.3, 104.6, 20.0, g, 850.0, 0.4, 0.01);
    const auto fit = fitBacklightPsf(img, 20.0);
    EXPECT_NEAR(fit.sigma, sigma, 0.01 * sigma);
    EXPECT_NEAR(fit.centreX, 117.3, 0.1);
    EXPECT_NEAR(fit.centreY, 104.6, 0.1);
    EXPECT_NEAR(fit.peak_cd_m2, 850.0, 0.01 * 850);
    EXPECT_NEAR(fit.background_cd_m2, 0.4 + 850 * g(5.0), 0.02 * 850);  // border: ~5 spacings out
    EXPECT_LT(fit.rmsResidual, 0.01);
    ASSERT_EQ(fit.radial.size(), 17u);  // 0 … 4 spacings in 0.25 steps
    for (size_t i = 0; i < fit.radial.size(); ++i) EXPECT_NEAR(fit.radial[i], g(0.25 * double(i)), 0.02) << i;
    std::cout << "[ figures ] Gaussian LED sigma 1.3: fitted " << fit.sigma << ", centre (" << fit.centreX << ", "
              << fit.centreY << "), rms residual " << fit.rmsResidual << "\n";
}

// A non-Gaussian PSF with heavy tails (a Moffat profile, β = 2.5, typical of diffuser optics): the
// Gaussian fit is a compromise (residual > 1 % of peak), the radial profile follows the truth within
// 0.03 (annulus means of a curved profile are not point values).
TEST(BacklightPsfFit, RadialProfileFollowsANonGaussianPsf) {
    const auto f = [](double r) { return std::pow(1 + r * r, -2.5); };
    const Image img = capture(201, 201, 100.0, 100.0, 16.0, f, 500.0, 0.0, 0.0);
    const auto fit = fitBacklightPsf(img, 16.0);
    EXPECT_GT(fit.rmsResidual, 0.01);
    for (size_t i = 1; i < fit.radial.size(); ++i) EXPECT_NEAR(fit.radial[i], f(0.25 * double(i)), 0.03) << i;
}

TEST(BacklightPsfFit, RefusesBadCaptures) {
    const auto msg = [](const Image& img, double spacing) {
        try {
            fitBacklightPsf(img, spacing);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    EXPECT_NE(msg(Image(4, 4, 1, 1.0f), 2).find("expected at least 8x8"), std::string::npos);
    EXPECT_NE(msg(Image(32, 32, 1, 1.0f), 4).find("is not above the border"), std::string::npos);
    Image nan(32, 32, 1, 0.0f);
    nan.at(3, 5) = std::nanf("");
    EXPECT_NE(msg(nan, 4).find("pixel (3, 5) is nan"), std::string::npos);
    EXPECT_NE(msg(Image(32, 32, 1, 0.0f), 0).find("LED spacing 0 px"), std::string::npos);
}

// The capture as the CLI gets it: an EXR in cd/m² (written and read with hdrvr's image I/O), fitted,
// and put into a dual-modulation profile that loads back identically.
TEST(BacklightPsfFit, FromExrIntoADualModulationProfile) {
    const auto g = [](double r) { return std::exp(-0.5 * r * r / (0.9 * 0.9)); };
    const Image img = capture(160, 120, 80.2, 60.7, 14.0, g, 4000.0, 2.0, 0.005);
    const auto file = std::filesystem::temp_directory_path() / ("hdrvr_psf_" + std::to_string(::getpid()) + ".exr");
    writeExr(file, img);
    const ExrImage back = readExr(file);
    std::filesystem::remove(file);
    const auto fit = fitBacklightPsf(back.luminance, 14.0);
    EXPECT_NEAR(fit.sigma, 0.9, 0.01 * 0.9);
    const ProfileLibrary lib({std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays"});
    std::vector<CurvePoint> panel;
    for (int d = 0; d <= 255; d += 15) panel.push_back({double(d), 0.004 + 4000.0 * std::pow(d / 255.0, 2.2)});
    const CharacteristicCurve curve(panel, 255, "panel.csv");
    const auto p = dualModulationCalibratedProfile(lib.load("hdr-led-8500"), "led-measured", fit, &curve);
    EXPECT_EQ(p.kind(), DisplayKind::DualModulation);
    EXPECT_EQ(p.spec().backlight->cols, 46);
    EXPECT_DOUBLE_EQ(p.spec().backlight->psf_sigma, fit.sigma);
    EXPECT_EQ(p.spec().backlight->psf_radial, fit.radial);
    EXPECT_DOUBLE_EQ(p.peak().cd_m2, 4000.004);
    EXPECT_NEAR(p.spec().panel.contrast, 4000.004 / 0.004, 1e-6);
    const auto q = parseDisplayProfile(displayProfileToJson(p), "round-trip");
    EXPECT_EQ(displayProfileToJson(q), displayProfileToJson(p));
    EXPECT_THROW(dualModulationCalibratedProfile(lib.load("lcd-medical-800"), "x", fit, nullptr), InputError);
}
