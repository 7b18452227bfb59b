// Dual modulation: a low-resolution backlight (LED grid or projector) behind a high-resolution
// panel; the light is split between them (Seetzen et al. 2004, hdr/dual_modulation.h) and the
// display forward-simulated. Writes backlight.png and panel.png (16-bit samples = drive values).
#include "hdr/display/display_processor.h"

#include "hdr/display/dual_modulation.h"

#include <chrono>
#include <cmath>

namespace hdrvr {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void requireFinitePositive(const DisplayProfileSpec& s, const char* field, double v, double unitsMin = 0.0) {
    if (!std::isfinite(v) || !(v > unitsMin))
        refuseProfile(s, std::string(field) + " " + profileNumber(v) + " is not a finite value above " + profileNumber(unitsMin));
}

class DualModulationProcessor final : public DisplayProcessor {
public:
    DisplayKind kind() const override { return DisplayKind::DualModulation; }

    void validate(const DisplayProfileSpec& s) const override {
        requireFinitePositive(s, "panel.contrast", s.panel.contrast, 1.0);
        if (!s.backlight) refuseProfile(s, "kind dual-modulation needs a 'backlight' section; none given");
        const auto& b = *s.backlight;
        if (b.cols < 1 || b.rows < 1 || b.cols > 8192 || b.rows > 8192)
            refuseProfile(s, "backlight resolution " + std::to_string(b.cols) + "x" + std::to_string(b.rows) +
                                 " is not within 1x1..8192x8192");
        if (b.drive_bits < 1 || b.drive_bits > 16)
            refuseProfile(s, "backlight.drive_bits " + std::to_string(b.drive_bits) + " is not in 1..16");
        if (b.drive_bits > capacityBits(b.encoding))
            refuseProfile(s, std::string("backlight.encoding ") + toString(b.encoding) + " holds " +
                                 std::to_string(capacityBits(b.encoding)) + " bits; backlight.drive_bits is " +
                                 std::to_string(b.drive_bits) + " (use rg16, or fewer drive bits)");
        if (b.psf_radial.empty()) {
            requireFinitePositive(s, "backlight.psf.sigma", b.psf_sigma);
        } else {
            double sum = 0;
            for (size_t i = 0; i < b.psf_radial.size(); ++i) {
                if (!std::isfinite(b.psf_radial[i]) || b.psf_radial[i] < 0)
                    refuseProfile(s, "backlight.psf.radial[" + std::to_string(i) + "] " + profileNumber(b.psf_radial[i]) +
                                         " is not a finite weight >= 0");
                sum += b.psf_radial[i];
            }
            if (!(sum > 0)) refuseProfile(s, "backlight.psf.radial sums to " + profileNumber(sum) + "; expected a positive sum");
            requireFinitePositive(s, "backlight.psf.radial_step", b.psf_radial_step);
        }
        if (!(b.leak >= 0 && b.leak < 1)) refuseProfile(s, "backlight.leak " + profileNumber(b.leak) + " is not in [0, 1)");
        // Black of the model (backlight at leak through a closed panel) may not exceed the stated black.
        // We take the stated black as the model's floor: leak·peak/contrast ≤ black.
    }

    bool writesProfileField(std::string_view field) const override { return field == "panel.contrast"; }

    void present(DisplayFrame& f, const DisplayProfile& profile, const PresentOptions& options,
                 const std::function<void(double)>& report) const override {
        const auto t1 = Clock::now();
        const BacklightModel model(profile, f.width, f.height);
        Factorization fz = factorizeDualModulation(f.target, profile, model, options.dual_modulation_iterations,
                                                   options.factorization);
        f.factorization = fz.method;
        f.factorization_kept_seetzen = fz.kept_seetzen;
        f.seconds_factorize = since(t1);
        report(0.45);
        const auto t2 = Clock::now();
        f.simulated = simulateDualModulation(fz, profile, model, f.width, f.height);
        f.seconds_forward = since(t2);
        f.backlight_cols = model.cols();
        f.backlight_rows = model.rows();
        f.backlight_drive = std::move(fz.backlight_drive);
        f.panel_drive = std::move(fz.panel_drive);
        f.clipped_pixels = fz.clipped_high + fz.clipped_low;
        f.clipped_backlight_dim = fz.clipped_high;
        f.clipped_halo = fz.clipped_low;
    }

    std::vector<DriveFile> driveFiles(const DisplayFrame& f, const DisplayProfile&) const override {
        // Drive values stored as they are (16-bit PNG sample = drive value).
        return {{"backlight.png", f.backlight_cols, f.backlight_rows, 16, f.backlight_drive},
                {"panel.png", f.width, f.height, 16, f.panel_drive}};
    }

    int driveBits(const DisplayProfile& profile) const override { return profile.spec().panel.bits; }
    // The panel at full backlight.
    std::function<double(double)> driveLuminance(const DisplayProfile& profile) const override {
        return panelLuminance(profile);
    }
    bool factorizes() const override { return true; }
    std::string benchStage() const override { return "factorize"; }
};

}  // namespace

const DisplayProcessor& dualModulationProcessor() {
    static const DualModulationProcessor p;
    return p;
}

}  // namespace hdrvr
