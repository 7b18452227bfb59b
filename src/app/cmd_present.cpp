// hdrvr present [IN.exr] --profile P --out DIR   and   hdrvr tonemap IN.exr --profile P --exposure S… --out OUT.png
#include "app/cli.h"
#include "app/exposure_preview.h"
#include "app/progress_line.h"
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "core/output_set.h"
#include "hdr/io/present_io.h"
#include "hdr/display/test_images.h"
#include "hdr/display/tone_map.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <fstream>
#include <iostream>
#include <sstream>

namespace hdrvr::cli {
namespace fs = std::filesystem;

namespace {

std::string stopsLabel(double s) {
    std::ostringstream o;
    o << std::showpos << s;
    return o.str();
}

}  // namespace

DriveImage exposurePreview(const Image& luminance, double stops) {
    return toneMapLogLinear(luminance, profileLibrary().load("lcd-desktop-300"), stops);
}

void writeExposurePreviews(const Image& luminance, const fs::path& dir, const std::string& stem, nlohmann::json& files,
                           const ProgressCallback& progress) {
    // Photograph-like previews on an ordinary display, 2 f-stops apart (paper Fig. 1).
    int written = 0;
    for (double stops : {0.0, 2.0, 4.0}) {
        if (progress && !progress("previews", written++, 3, "files")) throw Cancelled();
        const DriveImage d = exposurePreview(luminance, stops);
        const std::string name = stem + "_" + stopsLabel(stops) + "stops.png";
        writePng8(dir / name, d.width, d.height, 1, to8bit(d));
        files.push_back(name);
    }
    if (progress && !progress("previews", 3, 3, "files")) throw Cancelled();
}

void addPresentCommand(CLI::App& app, Registry& r) {
    struct Opts {
        std::string input, profile = "hdr-projector-2700", out = "out", testImage = "default", size = "1280x720",
                    factorization = "jnd-optimal";
        bool json = false, jndMap = false, noPreviews = false, overwrite = false;
    };
    auto o = std::make_shared<Opts>();
    auto* sub = app.add_subcommand("present", "Turn an absolute-luminance EXR (cd/m²) into what a display needs, with a JND error report");
    sub->add_option("input", o->input, "Float EXR of luminance in cd/m² (channel Y, or R,G,B); none: a built-in test image");
    sub->add_option("--profile,-p", o->profile, "Display profile name or JSON file")->capture_default_str();
    sub->add_option("--out,-o", o->out,
                    "Output folder, written as one set: a new or empty folder, or an earlier present result (replaced whole)")
        ->capture_default_str();
    sub->add_flag("--overwrite", o->overwrite, "Write into an output folder that holds other files (same-named files are replaced)");
    sub->add_option("--test-image", o->testImage, "Built-in image when no input: default, smooth, edges")->capture_default_str();
    sub->add_option("--size", o->size, "Built-in image size WIDTHxHEIGHT")->capture_default_str();
    sub->add_flag("--jnd-map", o->jndMap, "sdr: map the image's JND range onto the display's instead of clipping");
    sub->add_flag("--no-previews", o->noPreviews, "Skip the tone-mapped preview PNGs");
    addFactorizationOption(sub, o->factorization);
    sub->add_flag("--json", o->json, "Print report.json on stdout");
    r.add(sub, [o]() -> int {
        const auto profile = profileLibrary().load(o->profile);
        Image lum;
        std::string source;
        if (o->input.empty()) {
            const auto [w, h] = parseImageSize(o->size);
            lum = syntheticTestImage(o->testImage, w, h);
            source = "built-in:" + o->testImage;
        } else {
            lum = readExr(o->input).luminance;
            source = o->input;
        }
        OutputSet output(o->out, "present", o->overwrite);
        const fs::path dir = output.staging();
        const ProgressCallback progress = app::cliProgress();
        PresentOptions opts;
        opts.jnd_range_map = o->jndMap;
        opts.factorization = parseFactorizationMethod(o->factorization);
        opts.progress = progress;
        const DisplayFrame frame = presentFrame(lum, profile, opts);
        printDisplayWarnings(frame);
        std::string text = writeDisplayFrame(frame, profile, dir, progress);
        if (o->input.empty()) writeExr(dir / "input.exr", lum);
        nlohmann::json report = nlohmann::json::parse(text);
        report["input"] = source;
        if (!o->noPreviews) {
            nlohmann::json files = report["files"];
            writeExposurePreviews(frame.simulated, dir, "preview", files, progress);
            report["files"] = files;
        }
        text = jsonText(report) + "\n";
        writeFileAtomically(dir / "report.json", text);
        output.commit(app::cliProgress());
        if (o->json) {
            std::cout << text;
        } else {
            const auto& e = frame.jnd_error_stats;
            std::cout << std::fixed << std::setprecision(3) << "present " << source << " (" << frame.width << "x" << frame.height
                      << ") on " << profile.name() << " [" << toString(profile.kind()) << "] → " << output.target().string() << "/\n"
                      << "  JND error   mean " << e.mean << "  p99 " << e.p99 << "  max " << e.max << " at (" << e.worst_x
                      << ", " << e.worst_y << ")\n"
                      << "  clipped " << frame.clipped_pixels << " px, extrapolated " << frame.census.extrapolated
                      << " px, non-finite " << frame.census.nonfinite << " px; " << std::setprecision(1)
                      << frame.seconds_total * 1e3 << " ms\n";
        }
        return kOk;
    });
}

void addTonemapCommand(CLI::App& app, Registry& r) {
    struct Opts {
        std::string input, profile = "lcd-desktop-300", out, map = "log-linear";
        std::vector<double> exposures{0.0};
        bool json = false;
    };
    auto o = std::make_shared<Opts>();
    auto* sub = app.add_subcommand("tonemap", "Tone-map an absolute-luminance EXR for an ordinary display (exposure series in f-stops)");
    sub->add_option("input", o->input, "Float EXR of luminance in cd/m²")->required();
    sub->add_option("--profile,-p", o->profile, "sdr display profile")->capture_default_str();
    sub->add_option("--exposure,-e", o->exposures, "Exposure(s) in f-stops; several give a series (e.g. -e 0 2 4)")->capture_default_str();
    sub->add_option("--map", o->map, "log-linear (paper §5, HDRShop-style) or jnd (image JND range → display JND range)")
        ->check(CLI::IsMember({"log-linear", "jnd"}))->capture_default_str();
    sub->add_option("--out,-o", o->out, "Output PNG; with several exposures the stops are added to the name")->required();
    sub->add_flag("--json", o->json, "Print one JSON object");
    r.add(sub, [o]() -> int {
        const auto profile = profileLibrary().load(o->profile);
        const Image lum = readExr(o->input).luminance;
        const fs::path out(o->out);
        nlohmann::json written = nlohmann::json::array();
        const auto save = [&](const DriveImage& d, const fs::path& file) {
            writePng8(file, d.width, d.height, 1, to8bit(d));
            written.push_back(file.string());
        };
        if (o->map == "jnd") {
            save(driveSdr(jndRangeMap(lum, profile), profile), out);
        } else {
            for (double s : o->exposures) {
                fs::path file = out;
                if (o->exposures.size() > 1)
                    file = out.parent_path() / (out.stem().string() + "_" + stopsLabel(s) + "stops" + out.extension().string());
                save(toneMapLogLinear(lum, profile, s), file);
            }
        }
        if (o->json) printJson({{"files", written}, {"profile", profile.name()}, {"map", o->map}});
        else for (const auto& f : written) std::cout << f.get<std::string>() << "\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
