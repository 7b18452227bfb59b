#include "hdr/io/present_io.h"

#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "core/output_set.h"
#include "hdr/perception/pq.h"

#include <nlohmann/json.hpp>

#include <algorithm>

namespace hdrvr {
namespace fs = std::filesystem;


LightLevels pqLightLevels(const std::vector<std::uint16_t>& codes, int bits, bool narrowRange) {
    LightLevels l;
    if (codes.empty()) return l;
    std::vector<double> cd(size_t(1) << bits);
    for (size_t c = 0; c < cd.size(); ++c) cd[c] = pqDecode(pqSignalFromCode(double(c), bits, narrowRange)).cd_m2;
    double sum = 0;
    for (auto c : codes) {
        const double v = cd[std::min<size_t>(c, cd.size() - 1)];
        l.max_cll = std::max(l.max_cll, v);
        sum += v;
    }
    l.max_fall = sum / double(codes.size());
    return l;
}

std::vector<PngChunk> pqPngChunks(const std::vector<std::uint16_t>& codes, const DisplayProfile& profile) {
    const auto& pq = profile.spec().pq;
    // H.273: colour primaries 9 = BT.2020, transfer 16 = SMPTE ST 2084, matrix 0 = identity (RGB/grey).
    constexpr int kBt2020 = 9, kPq = 16, kIdentity = 0;
    // BT.2020's primaries and D65: the container the PQ signal is defined in.
    const Chromaticity red{0.708, 0.292}, green{0.170, 0.797}, blue{0.131, 0.046}, d65{0.3127, 0.3290};
    const LightLevels l = pqLightLevels(codes, pq.bits, pq.narrow_range);
    return {pngCicpChunk(kBt2020, kPq, kIdentity, !pq.narrow_range),
            pngMdcvChunk(red, green, blue, d65, profile.peak().cd_m2, profile.black().cd_m2),
            pngClliChunk(l.max_cll, l.max_fall)};
}

std::string writeDisplayFrame(const DisplayFrame& f, const DisplayProfile& profile, const fs::path& dir,
                              const ProgressCallback& progress, const ScreenReport* screen) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error("cannot create output folder " + dir.string() + ": " + ec.message());
    nlohmann::json files = nlohmann::json::array();
    const std::vector<DriveFile> drive = displayProcessor(f.kind).driveFiles(f, profile);
    // The drive image(s), simulated.exr and jnd_error.exr; report.json is small.
    const int images = static_cast<int>(drive.size()) + 2;
    const auto add = [&](const std::string& name) {
        if (progress && !progress("write", static_cast<std::int64_t>(files.size()), images, "files")) throw Cancelled();
        files.push_back(name);
        return dir / name;
    };
    const int W = f.width, H = f.height;
    for (const DriveFile& d : drive) {
        if (d.png_bits == 8) {
            const std::vector<std::uint8_t> v(d.samples.begin(), d.samples.end());
            writePng8(add(d.name), d.width, d.height, 1, v);
        } else {
            writePng16(add(d.name), d.width, d.height, 1, d.samples,
                       {d.significant_bits, d.pq_signal ? pqPngChunks(f.panel_drive, profile) : std::vector<PngChunk>{}});
        }
    }
    writeExr(add("simulated.exr"), f.simulated);
    writeExr(add("jnd_error.exr"), f.jnd_error);
    if (progress && !progress("write", images, images, "files")) throw Cancelled();
    const auto& e = f.jnd_error_stats;
    nlohmann::json report = {
        {"profile", profile.name()},
        {"kind", toString(f.kind)},
        {"width", W},
        {"height", H},
        {"jnd_min", profile.jndMin().value},
        {"jnd_max", profile.jndMax().value},
        {"jnd_steps", profile.jndSteps()},
        {"jnd_error", {{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"worst_x", e.worst_x}, {"worst_y", e.worst_y}, {"nonfinite", e.nonfinite}}},
        {"clipped_pixels", f.clipped_pixels},
        {"below_black_pixels", f.census.below_black},
        {"above_peak_pixels", f.census.above_peak},
        {"extrapolated_pixels", f.census.extrapolated},
        {"nonfinite_pixels", f.census.nonfinite},
        {"seconds", f.seconds_total},
        {"seconds_factorize", f.seconds_factorize},
        {"seconds_forward", f.seconds_forward},
    };
    if (displayProcessor(f.kind).factorizes()) {
        report["backlight"] = {{"cols", f.backlight_cols}, {"rows", f.backlight_rows}};
        report["factorization"] = toString(f.factorization);
        if (f.factorization == FactorizationMethod::JndOptimal) report["factorization_kept_seetzen"] = f.factorization_kept_seetzen;
        report["clipped_halo_pixels"] = f.clipped_halo;
        report["clipped_backlight_dim_pixels"] = f.clipped_backlight_dim;
    }
    report["warnings"] = f.warnings;
    if (screen) {
        nlohmann::json sj = {{"name", screen->name}, {"depth", screen->depth}, {"x", screen->x}, {"y", screen->y},
                             {"width", screen->width}, {"height", screen->height}, {"bits_reaching", screen->bits_reaching},
                             {"code_bits", screen->code_bits}, {"note", screen->note}};
        if (screen->nearest && screen->dithered) {
            const auto stats = [](const JndErrorStats& s) { return nlohmann::json{{"mean", s.mean}, {"p99", s.p99}, {"max", s.max}}; };
            sj["dither"] = toString(screen->dither);
            sj["jnd_error"] = {{"nearest", {{"pixel", stats(screen->nearest->pixel)}, {"box", stats(screen->nearest->box)}}},
                               {toString(screen->dither), {{"pixel", stats(screen->dithered->pixel)}, {"box", stats(screen->dithered->box)}}}};
        }
        report["screen"] = sj;
    }
    files.push_back("report.json");
    report["files"] = files;
    std::string text = report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    writeFileAtomically(dir / "report.json", text);
    return text;
}

}  // namespace hdrvr
