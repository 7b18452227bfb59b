#pragma once
// One processor per display kind behind one interface, as OpenColorIO's Config → display →
// Processor (STYLE.md §3): a DisplayProfile names its kind, the kind's processor knows everything
// that differs between kinds — which parts of a profile it needs and how they are checked, how a
// luminance image becomes drive values and what the display then shows, which files it writes,
// and what a screen shows of its drive codes. Everything else (the clamp to the display's range,
// the JND error map, the warnings, report.json) is the same for every kind and stays in
// present.cpp / present_io.cpp.
//
// A new display kind is one file here, <kind>_processor.cpp defining `const DisplayProcessor&
// <kind>Processor()` (the build finds it and lists it in the registry), plus its profiles in
// resources/displays/. Outside this folder nothing branches on a kind
// (tests/source_tree_test.cpp keeps it so).
#include "hdr/display/display_profile.h"
#include "hdr/display/present.h"

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hdrvr {

// A drive image as a file of the output set (present_io.h writes it as a PNG): samples row-major,
// one channel, stored as they are in an 8- or 16-bit PNG.
struct DriveFile {
    std::string name;  // "panel.png"
    int width = 0, height = 0;
    int png_bits = 16;  // 8 or 16 bits per sample
    std::vector<std::uint16_t> samples;
    int significant_bits = 0;  // sBIT, 0 for none (16-bit files only)
    // The frame carries SMPTE ST 2084 code values in BT.2020: tag it with cICP, mDCv and cLLi
    // (present_io.h pqPngChunks) so that an HDR-aware reader decodes it.
    bool pq_signal = false;
};

class DisplayProcessor {
public:
    virtual ~DisplayProcessor() = default;

    // The profile's JSON "kind" (resources/displays/*.json), e.g. "dual-modulation".
    virtual DisplayKind kind() const = 0;

    // The checks a profile of this kind needs beyond the common ones (DisplayProfile's constructor
    // calls it after those). Throws InputError through refuseProfile.
    virtual void validate(const DisplayProfileSpec& spec) const = 0;
    // Optional JSON fields this kind reads, written back by displayProfileToJson only for it:
    // "panel.contrast", "pq".
    virtual bool writesProfileField(std::string_view field) const = 0;

    // From the clamped request (frame.target, cd/m² at the eye) to the drive values
    // (frame.panel_drive, frame.backlight_*) and what the display shows (frame.simulated), with
    // the timings and the clipped-pixel counts; may replace frame.target (sdr's JND range map).
    // `report` takes the fraction done (0.15 … 0.6 of presentFrame's progress).
    virtual void present(DisplayFrame& frame, const DisplayProfile& profile, const PresentOptions& options,
                         const std::function<void(double)>& report) const = 0;
    // The drive images of a frame as files (present_io.h adds simulated.exr, jnd_error.exr, report.json).
    virtual std::vector<DriveFile> driveFiles(const DisplayFrame& frame, const DisplayProfile& profile) const = 0;

    // Bits of frame.panel_drive (what a screen shows of this display, display_image.h).
    virtual int driveBits(const DisplayProfile& profile) const = 0;
    // The light a drive code stands for, cd/m² at the eye, to judge what a screen with fewer bits
    // does to it.
    virtual std::function<double(double code)> driveLuminance(const DisplayProfile& profile) const = 0;

    // A display that splits the light between a backlight and a panel: PresentOptions::factorization
    // chooses how, and frames carry a backlight drive.
    virtual bool factorizes() const { return false; }
    // An image of a wider range than the display's is shown JND-range mapped in the viewer (an
    // ordinary panel) rather than clipped (a display with the range for it).
    virtual bool viewerMapsJndRange() const { return false; }
    // What its present() step is called in `hdrvr bench present` ("PQ encode").
    virtual std::string benchStage() const = 0;
};

// The processor of a kind. Throws InputError for a kind without one (never for a profile's kind:
// a profile's kind comes from the registry).
const DisplayProcessor& displayProcessor(DisplayKind kind);
inline const DisplayProcessor& displayProcessor(const DisplayProfile& profile) { return displayProcessor(profile.kind()); }
// The processor registered under a JSON "kind" name, or nullptr.
const DisplayProcessor* findDisplayProcessor(std::string_view name);
// Every registered kind, in the registry's order, and their names as a list: "dual-modulation, pq, sdr".
const std::vector<const DisplayProcessor*>& displayProcessors();
std::string displayKindList();

// A panel's light at drive level `ddl`, cd/m² at the eye: black + panelOutput(ddl) · (peak − black)
// + ambient (for dual modulation: the panel at full backlight).
std::function<double(double ddl)> panelLuminance(const DisplayProfile& profile);

// n-bit codes left-aligned in 16 bits (code · 2^(16 − n)), as 16-bit PNGs with sBIT n carry them.
std::vector<std::uint16_t> leftAlignedTo16Bits(const std::vector<std::uint16_t>& codes, int bits);

// The error a processor's validate throws: "display profile 'NAME': WHAT".
[[noreturn]] void refuseProfile(const DisplayProfileSpec& spec, const std::string& what);
// A number as profile errors print it (std::ostream's default: 6 significant digits).
std::string profileNumber(double v);

}  // namespace hdrvr
