// PQ (HDR10): SMPTE ST 2084 code values of the emitted light; the monitor shows each code's decoded
// light, limited to what its panel can make. Writes pq.png: the n-bit codes left-aligned in 16 bits
// (sample = code · 2^(16 − n)) with sBIT and the cICP/mDCv/cLLi that mark it PQ.
#include "hdr/display/display_processor.h"

#include "core/parallel.h"
#include "hdr/perception/pq.h"
#include "core/quantize.h"

#include <algorithm>
#include <chrono>

namespace hdrvr {
namespace {

using Clock = std::chrono::steady_clock;

class PqProcessor final : public DisplayProcessor {
public:
    DisplayKind kind() const override { return DisplayKind::Pq; }

    void validate(const DisplayProfileSpec& s) const override {
        if (s.pq.bits < 8 || s.pq.bits > 16) refuseProfile(s, "pq.bits " + std::to_string(s.pq.bits) + " is not in 8..16");
        if (s.peak_cd_m2 > 10000.0)
            refuseProfile(s, "peak " + profileNumber(s.peak_cd_m2) + " cd/m² is above the 10000 cd/m² that ST 2084 can encode");
    }

    bool writesProfileField(std::string_view field) const override { return field == "pq"; }

    void present(DisplayFrame& f, const DisplayProfile& profile, const PresentOptions&,
                 const std::function<void(double)>&) const override {
        // ST 2084 encodes emitted light: the request at the eye less reflected ambient.
        const auto t1 = Clock::now();
        const auto& s = profile.spec();
        const int bits = s.pq.bits;
        const bool narrow = s.pq.narrow_range;
        const double amb = s.ambient_cd_m2, black = s.black_cd_m2, peak = s.peak_cd_m2;
        // Code k+1 is chosen from the luminance where the signal crosses k + ½ (ST 2084 rounding),
        // so per pixel only a threshold lookup remains; the monitor shows each code's decoded
        // light, limited to what its panel can make.
        const int lo = static_cast<int>(pqCodeFromSignal(0.0, bits, narrow)), hi = static_cast<int>(pqCodeFromSignal(1.0, bits, narrow));
        std::vector<float> thresholds;
        std::vector<float> shown;
        for (int k = lo; k < hi; ++k) thresholds.push_back(static_cast<float>(pqDecode(pqSignalFromCode(k + 0.5, bits, narrow)).cd_m2));
        for (int k = lo; k <= hi; ++k)
            shown.push_back(static_cast<float>(std::clamp(pqDecode(pqSignalFromCode(k, bits, narrow)).cd_m2, black, peak) + amb));
        const ThresholdIndex codeOf(std::move(thresholds));
        f.panel_drive.resize(f.target.pixels());
        f.simulated = Image(f.width, f.height, 1);
        parallelFor(0, static_cast<std::ptrdiff_t>(f.target.pixels()), [&](std::ptrdiff_t a, std::ptrdiff_t b) {
            for (std::ptrdiff_t i = a; i < b; ++i) {
                const float emitted = static_cast<float>(std::clamp(f.target.data[i] - amb, black, peak));
                const std::uint32_t c = codeOf(emitted);
                f.panel_drive[i] = static_cast<std::uint16_t>(lo + c);
                f.simulated.data[i] = shown[c];
            }
        }, 4096);
        f.seconds_factorize = std::chrono::duration<double>(Clock::now() - t1).count();
    }

    std::vector<DriveFile> driveFiles(const DisplayFrame& f, const DisplayProfile& profile) const override {
        // n-bit code values scaled to fill 16 bits: sample = code << (16 − bits).
        const int bits = profile.spec().pq.bits;
        return {{"pq.png", f.width, f.height, 16, leftAlignedTo16Bits(f.panel_drive, bits), bits, true}};
    }

    int driveBits(const DisplayProfile& profile) const override { return profile.spec().pq.bits; }
    // The ST 2084 EOTF of the code (the profile's range and bits).
    std::function<double(double)> driveLuminance(const DisplayProfile& profile) const override {
        const int bits = profile.spec().pq.bits;
        const bool narrow = profile.spec().pq.narrow_range;
        return [bits, narrow](double code) { return pqDecode(pqSignalFromCode(code, bits, narrow)).cd_m2; };
    }
    std::string benchStage() const override { return "PQ encode"; }
};

}  // namespace

const DisplayProcessor& pqProcessor() {
    static const PqProcessor p;
    return p;
}

}  // namespace hdrvr
