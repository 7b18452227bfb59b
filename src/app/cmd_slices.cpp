// hdrvr slices INPUT [--series …] [--at X,Y,Z] [--window W --level L] [--size N] [--crosshair]
// [--neurological] --out DIR: the axial, coronal and sagittal planes through a patient point, resampled
// in patient space with their orientation letters burnt in (the viewer's slice views draw the same).
#include "app/cli.h"
#include "app/progress_line.h"
#include "app/render_input.h"
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "core/output_set.h"
#include "app/sources/volume_source.h"
#include "render/mpr.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>

namespace hdrvr::cli {
namespace fs = std::filesystem;

namespace {

struct SlicesOpts {
    std::string input, raw, series, at, out = "slices-out";
    double window = 0, level = 0;
    CLI::Option *windowOpt = nullptr, *levelOpt = nullptr;  // given on the command line when count() > 0
    int size = 0;
    bool crosshair = false, neurological = false, json = false, showPhi = false, overwrite = false;
};

nlohmann::json vec(const Vec3& v) {
    auto r = [](double x) { return std::round(x * 1e4) / 1e4 + 0.0; };
    return nlohmann::json::array({r(v[0]), r(v[1]), r(v[2])});
}

}  // namespace

void addSlicesCommand(CLI::App& app, Registry& r) {
    auto o = std::make_shared<SlicesOpts>();
    auto* sub = app.add_subcommand(
        "slices",
        "Axial, coronal and sagittal slices through a patient point, resampled in patient space (LPS) and labelled at "
        "their edges. Radiological convention: axial seen from the feet (anterior up, the patient's right on the "
        "viewer's left), coronal superior up with the patient's right on the left, sagittal superior up with anterior "
        "on the left");
    addVolumeInputOptions(sub, o->input, o->raw, o->series);
    sub->add_option("--at", o->at, "Point X,Y,Z (mm, LPS patient coordinates) all three planes pass through "
                                   "(default: the volume's centre)");
    o->windowOpt = sub->add_option("--window", o->window, "Window width (HU for CT, stored units otherwise; default 400 HU, or the data range)");
    o->levelOpt = sub->add_option("--level", o->level, "Window centre (same units as --window; default 40 HU, or mid-range)");
    sub->add_option("--size", o->size, "Pixels along each image's longer side (default: the volume's finest spacing)")
        ->check(CLI::Range(0, 8192));
    sub->add_flag("--crosshair", o->crosshair, "Draw the other two planes' lines through the point");
    sub->add_flag("--neurological", o->neurological,
                  "Neurological convention: the patient's right on the viewer's right in axial and coronal");
    sub->add_option("--out,-o", o->out, "Output folder (axial.png, coronal.png, sagittal.png, report.json)")
        ->capture_default_str();
    sub->add_flag("--json", o->json, "Print report.json on stdout");
    sub->add_flag("--show-phi", o->showPhi, "Store the input's path in report.json (folder names may carry patient names)");
    sub->add_flag("--overwrite", o->overwrite, "Write into an output folder that holds other files (same-named files are replaced)");
    r.add(sub, [o]() -> int {
        const std::optional<Vec3> given = o->at.empty() ? std::nullopt : std::optional<Vec3>(parsePatientPoint(o->at, "--at"));
        const sources::LoadedVolume in = sources::resolveVolume(o->input, o->raw, o->series, app::cliProgress());
        if (!in.warnings.empty()) app::clearCliProgress();
        for (const auto& warning : in.warnings) std::cerr << "hdrvr: warning: " << warning << "\n";
        OutputSet output(o->out, "slices", o->overwrite);
        const Volume& v = *in.volume;
        const Vec3 at = given ? *given : volumeCentre(v);
        SliceWindow wl = defaultSliceWindow(v);
        if (o->windowOpt->count() > 0) {
            if (!(o->window > 0) || !std::isfinite(o->window))
                throw InputError("--window " + std::to_string(o->window) + " is not a positive width");
            wl.window = o->window;
        }
        if (o->levelOpt->count() > 0) {
            if (!std::isfinite(o->level)) throw InputError("--level is not a finite number");
            wl.level = o->level;
        }
        SliceOptions so;
        so.size = o->size;
        so.convention = o->neurological ? SliceConvention::Neurological : SliceConvention::Radiological;

        const fs::path dir = output.staging();
        nlohmann::json views = nlohmann::json::object(), files = nlohmann::json::array();
        std::vector<std::pair<fs::path, LabelledSlice>> images;
        for (const SlicePlane plane : {SlicePlane::Axial, SlicePlane::Coronal, SlicePlane::Sagittal}) {
            const SliceGeometry g = sliceGeometry(v, plane, at, so);
            const LabelledSlice img = labelSlice(windowSlice(resampleSlice(v, g), wl), g, o->crosshair, at);
            const std::string file = std::string(toString(plane)) + ".png";
            views[toString(plane)] = {
                {"file", file},
                {"labels", {{"top", g.labels.top}, {"bottom", g.labels.bottom}, {"left", g.labels.left}, {"right", g.labels.right}}},
                {"pixel_spacing_mm", g.pixel_mm},
                {"centre_lps_mm", vec(g.centre_lps)},
                {"image_px", {g.width, g.height}},
                // Where the image sits in the PNG: the letters are in the margin around it.
                {"margin_px", {img.margin_x, img.margin_y}},
                {"right_lps", vec(g.right)},
                {"down_lps", vec(g.down)},
            };
            files.push_back(file);
            images.emplace_back(dir / file, img);
        }
        nlohmann::json report = {
            {"input", sources::reportSource(in, o->showPhi)},
            {"warnings", in.warnings},
            {"volume", {{"dims", v.dims}, {"spacing_mm", v.spacing_mm}, {"modality", v.modality}}},
            {"convention", toString(so.convention)},
            {"at_lps_mm", vec(at)},
            {"window", {{"window", wl.window}, {"level", wl.level}, {"unit", sliceValueUnit(v)}}},
            {"crosshair", o->crosshair},
            {"views", views},
        };
        files.push_back("report.json");
        report["files"] = files;
        const std::string text = jsonText(report) + "\n";
        for (const auto& [file, img] : images) writePng8(file, img.width, img.height, 3, img.rgb);
        writeFileAtomically(dir / "report.json", text);
        output.commit(app::cliProgress());
        if (o->json) {
            std::cout << text;
        } else {
            std::cout << "slices " << in.source << " through (" << std::fixed << std::setprecision(1) << at[0] << ", "
                      << at[1] << ", " << at[2] << ") mm LPS, " << toString(so.convention) << ", W " << wl.window << " L "
                      << wl.level << " " << sliceValueUnit(v) << " → " << output.target().string() << "/\n";
            for (const auto& [name, view] : views.items())
                std::cout << "  " << name << ": top " << view["labels"]["top"].get<std::string>() << ", left "
                          << view["labels"]["left"].get<std::string>() << ", " << std::setprecision(3)
                          << view["pixel_spacing_mm"].get<double>() << " mm/px\n";
        }
        return kOk;
    });
}

}  // namespace hdrvr::cli
