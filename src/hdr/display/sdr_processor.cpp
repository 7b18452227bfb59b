// SDR: drive levels through the panel response (gamma, GSDF-calibrated or measured), optionally
// after mapping the image's JND range onto the display's (hdr/tone_map.h jndRangeMap). Writes
// display.png: 8-bit drive levels, or more bits left-aligned in 16 with sBIT.
#include "hdr/display/display_processor.h"

#include "hdr/display/tone_map.h"

#include <chrono>

namespace hdrvr {
namespace {

using Clock = std::chrono::steady_clock;

class SdrProcessor final : public DisplayProcessor {
public:
    DisplayKind kind() const override { return DisplayKind::Sdr; }

    void validate(const DisplayProfileSpec&) const override {}  // the panel is checked for every kind

    bool writesProfileField(std::string_view) const override { return false; }

    void present(DisplayFrame& f, const DisplayProfile& profile, const PresentOptions& options,
                 const std::function<void(double)>&) const override {
        const auto t1 = Clock::now();
        if (options.jnd_range_map) f.target = jndRangeMap(f.target, profile);
        const DriveImage d = driveSdr(f.target, profile);
        f.seconds_factorize = std::chrono::duration<double>(Clock::now() - t1).count();
        f.panel_drive = d.ddl;
        f.simulated = simulateSdr(d, profile);
    }

    std::vector<DriveFile> driveFiles(const DisplayFrame& f, const DisplayProfile& profile) const override {
        const int bits = profile.spec().panel.bits;
        if (bits <= 8) return {{"display.png", f.width, f.height, 8, f.panel_drive}};
        return {{"display.png", f.width, f.height, 16, leftAlignedTo16Bits(f.panel_drive, bits), bits}};
    }

    int driveBits(const DisplayProfile& profile) const override { return profile.spec().panel.bits; }
    std::function<double(double)> driveLuminance(const DisplayProfile& profile) const override { return panelLuminance(profile); }
    bool viewerMapsJndRange() const override { return true; }
    std::string benchStage() const override { return "sdr drive"; }
};

}  // namespace

const DisplayProcessor& sdrProcessor() {
    static const SdrProcessor p;
    return p;
}

}  // namespace hdrvr
