#pragma once
// A display profile: an immutable, validated model of one display (STYLE.md §3), in the spirit of a
// colour-management display/view: it knows the display's luminance range, its JND budget, its panel
// response and, for dual modulation, its backlight. Renderers never see it; display processors
// (present.h) turn luminance into what the display needs through it.
#include "core/units.h"

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hdrvr {

// A display kind: the JSON "kind" of a profile, the key of its processor (display/display_processor.h).
// A value names a registered kind: parseDisplayProfile takes it from the registry, code that builds
// a profile of a built-in kind names one of the constants below.
class DisplayKind {
public:
    static const DisplayKind DualModulation, Pq, Sdr;

    constexpr DisplayKind() = default;  // sdr
    constexpr explicit DisplayKind(const char* name) : name_(name) {}
    constexpr const char* name() const { return name_; }
    friend bool operator==(DisplayKind a, DisplayKind b) { return std::string_view(a.name_) == b.name_; }

private:
    const char* name_ = "sdr";  // static storage: a literal
};
inline constexpr DisplayKind DisplayKind::DualModulation{"dual-modulation"};
inline constexpr DisplayKind DisplayKind::Pq{"pq"};
inline constexpr DisplayKind DisplayKind::Sdr{"sdr"};
inline const char* toString(DisplayKind k) { return k.name(); }  // "dual-modulation", "pq", "sdr"

struct Chromaticity {
    double x = 0.0, y = 0.0;  // CIE 1931 xy
};

struct Primaries {
    Chromaticity red{0.640, 0.330}, green{0.300, 0.600}, blue{0.150, 0.060};  // Rec. 709 / sRGB
    Chromaticity white{0.3127, 0.3290};                                       // D65
};

// How a drive level (DDL, 0 … 2^bits − 1) becomes light.
struct PanelResponse {
    enum class Model { Gamma, Gsdf, Table };
    Model model = Model::Gamma;
    int bits = 8;
    double gamma = 2.2;  // Model::Gamma: relative output = (ddl / max)^gamma
    // Model::Table: measured (ddl, cd/m²) pairs, strictly increasing in both, without ambient;
    // interpolated monotonically (Fritsch–Carlson, as characteristic_curve.h).
    std::vector<std::pair<double, double>> table;
    // Dual modulation: the panel's own on/off transmission ratio (its native contrast).
    double contrast = 1000.0;
};

// How a backlight's drive image leaves for its controller (a projector, or an LED controller that
// reads the grid from a screen), bit-exact:
//   grey8  — one 8-bit grey level (drive_bits ≤ 8);
//   grey10 — one 10-bit grey level (drive_bits ≤ 10; needs a depth-30 screen);
//   rg16   — the drive value left-aligned to 16 bits (v · 2^(16 − drive_bits)) and split over two
//            8-bit channels, high byte in red, low byte in green, blue 0 (drive_bits ≤ 16): how
//            research displays take 12 or 16 bits through an 8-bit link.
enum class BacklightEncoding { Grey8, Grey10, Rg16 };
const char* toString(BacklightEncoding e);  // "grey8", "grey10", "rg16"
int capacityBits(BacklightEncoding e);      // 8, 10, 16
// The encoding a profile without backlight.encoding gets: the narrowest that holds drive_bits.
BacklightEncoding defaultBacklightEncoding(int driveBits);

struct Backlight {
    enum class Type { Led, Projector };
    Type type = Type::Led;
    int cols = 0, rows = 0;  // LED grid or projector raster
    int drive_bits = 8;
    BacklightEncoding encoding = BacklightEncoding::Grey8;
    // Point spread function of one element on the panel, as a Gaussian of this standard deviation in
    // element spacings (LEDs are wide: ~1–2; a defocused projector pixel: ~0.5–1) …
    double psf_sigma = 1.0;
    // … or as a measured radial profile: weight at radius r = i · psf_radial_step (element spacings).
    std::vector<double> psf_radial;
    double psf_radial_step = 0.25;
    // Light that leaks when an element is driven at 0, relative to full drive (projector black level).
    double leak = 0.0;
};

struct PqSignal {
    int bits = 10;
    bool narrow_range = false;  // ITU-R BT.2100 narrow (64…940 for 10 bit) or full range
};

// A lookup table applied before the panel (calibration.h builds it): input level
// (0 … 2^input_bits − 1) → DDL (or, for "pq", corrected PQ code value) 0 … 2^panel.bits − 1.
struct CalibrationLut {
    std::string function = "gsdf";  // what the display follows through it: "gsdf" (PS3.14) or "pq" (ST 2084)
    int input_bits = 8;
    std::vector<int> lut;           // 2^input_bits entries, non-decreasing
    std::string date;               // ISO 8601 UTC of the measurement
    std::string measurements;       // the readings' source (file name)
    std::string display_class;      // "primary", "secondary" or empty
    std::optional<double> max_deviation_percent;            // of the readings, before calibration
    std::optional<double> predicted_max_deviation_percent;  // through the LUT
    friend bool operator==(const CalibrationLut&, const CalibrationLut&) = default;
};

// The luminances a profile may name: black, peak and ambient within 1e-6 … 1e5 cd/m². The lower
// end is that of hdrvr's JND table (gsdf.h, log10 L from −6); the upper is ten times PQ's 10,000
// cd/m² ceiling — no display comes near it, and beyond it the JND index extrapolated from PS3.14
// (valid to 4000 cd/m²) no longer means anything.
inline constexpr double kMinProfileLuminanceCdM2 = 1e-6;
inline constexpr double kMaxProfileLuminanceCdM2 = 1e5;

// Everything a profile says, as read from JSON. Validated by DisplayProfile's constructor.
struct DisplayProfileSpec {
    std::string name;
    std::string description;
    DisplayKind kind;  // sdr unless set
    double peak_cd_m2 = 0.0;
    double black_cd_m2 = 0.0;
    double ambient_cd_m2 = 0.0;  // reflected ambient luminance; adds to black and peak (PS3.14 §6)
    Primaries primaries;
    PanelResponse panel;
    std::optional<Backlight> backlight;  // required for dual-modulation
    PqSignal pq;
    std::optional<CalibrationLut> calibration;
};

class DisplayProfile {
public:
    // Throws InputError naming the field and the value when the spec is inconsistent.
    explicit DisplayProfile(DisplayProfileSpec spec);

    const DisplayProfileSpec& spec() const { return spec_; }
    const std::string& name() const { return spec_.name; }
    DisplayKind kind() const { return spec_.kind; }
    Luminance peak() const { return {spec_.peak_cd_m2}; }
    Luminance black() const { return {spec_.black_cd_m2}; }
    Luminance ambient() const { return {spec_.ambient_cd_m2}; }

    // What reaches the eye: emitted light plus reflected ambient (PS3.14 L'min, L'max).
    Luminance minLuminance() const { return {spec_.black_cd_m2 + spec_.ambient_cd_m2}; }
    Luminance maxLuminance() const { return {spec_.peak_cd_m2 + spec_.ambient_cd_m2}; }

    double contrast() const { return spec_.peak_cd_m2 / spec_.black_cd_m2; }  // native, no ambient
    double contrastWithAmbient() const { return maxLuminance().cd_m2 / minLuminance().cd_m2; }
    JndIndex jndMin() const { return jndMin_; }
    JndIndex jndMax() const { return jndMax_; }
    int jndSteps() const { return jndSteps_; }  // floor(jnd_max − jnd_min)

    // Perceived level (JNDs above this display's black, 0 … jnd_max − jnd_min) ↔ luminance at the eye.
    Luminance luminanceAtLevel(double jndAboveBlack) const;
    double levelOf(Luminance L) const;

    // Panel: relative light output (0 … 1 of full) for a drive level, and its inverse (fractional DDL).
    double panelOutput(double ddl) const;
    double panelDrive(double relativeOutput) const;
    int panelMaxDdl() const { return (1 << spec_.panel.bits) - 1; }

private:
    DisplayProfileSpec spec_;
    std::vector<double> tableDdl_, tableCdM2_, tableSlope_;  // Model::Table interpolation
    JndIndex jndMin_, jndMax_;
    int jndSteps_ = 0;
};

}  // namespace hdrvr
