// hdrvr render [INPUT] --operator … --tf ramp|auto|focus-context|PRESET|PRESET.json --profile P --out DIR
// hdrvr render --scene FILE.hdrvr.json [options that override the scene's] --out DIR
#include "app/cli.h"
#include "app/exposure_preview.h"
#include "app/progress_line.h"
#include "app/render_input.h"
#include "app/renderers.h"
#include "app/resources.h"
#include "dicom/head_phantom.h"
#include "dicom/secondary_capture.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "core/format_number.h"
#include "hdr/io/image_io.h"
#include "core/output_set.h"
#include "hdr/io/present_io.h"
#include "app/sources/volume_source.h"
#include "render/auto_tf.h"
#include "render/chroma.h"
#include "render/image_compare.h"
#include "render/io/preset_json.h"
#include "render/io/scene_json.h"
#include "render/tf_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>

namespace hdrvr::cli {
namespace fs = std::filesystem;

void addVolumeInputOptions(CLI::App* sub, std::string& input, std::string& raw, std::string& series) {
    sub->add_option("input", input, "DICOM folder/DICOMDIR/file, NRRD (.nrrd/.nhdr) or Stanford CT head folder; "
                                    "none: the built-in CT head phantom through the DICOM importer");
    sub->add_option("--series", series, "DICOM series: UID or index (default: the largest intact CT volume)");
    sub->add_option("--raw", raw, "Raw volume FILE:WxHxD:TYPE[:SXxSYxSZ] (as hdrvr render)");
}

Vec3 parsePatientPoint(const std::string& text, const std::string& option) {
    Vec3 p{};
    char tail = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &p[0], &p[1], &p[2], &tail) != 3 || !std::isfinite(p[0]) ||
        !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw InputError(option + " '" + text + "' is not X,Y,Z (three finite numbers, mm in LPS patient coordinates)");
    return p;
}

namespace {

struct Opts {
    std::string input, raw, series, op = "dvr", tf = "ramp", profile = "hdr-projector-2700", out = "render-out", size = "512x512";
    double azimuth = 0, elevation = 0, zoom = 1, step = RenderSettings{}.step_voxels, cubicMaxStep = 0, reference = 0, shading = 0, budget = 400;
    std::string focus;  // LO:HI value range for focus-context
    std::string renderer = kCpuRaycasterName, factorization = "jnd-optimal";
    bool perspective = false, plain = false, noSplit = false, cubic = false, json = false, sumMax = false, overwrite = false, showPhi = false;
    std::string crop, slab;
    std::vector<std::string> clips;
    std::string scene;  // a saved scene (render/io/scene_json.h); the options given beside it override it
    std::string dicomSc;  // --dicom-sc OUT.dcm
};

// "A,B,…" as `count` finite numbers separated by `sep`, or nullopt.
std::optional<std::vector<double>> parseNumbers(const std::string& text, size_t count, const char* seps) {
    std::vector<double> v;
    size_t at = 0;
    for (size_t i = 0; i < count; ++i) {
        const size_t end = i + 1 < count ? text.find(seps[i], at) : text.size();
        if (end == std::string::npos) return std::nullopt;
        const std::string part = text.substr(at, end - at);
        size_t used = 0;
        double x = 0;
        try {
            x = std::stod(part, &used);
        } catch (const std::exception&) {
            return std::nullopt;
        }
        if (used != part.size() || !std::isfinite(x)) return std::nullopt;
        v.push_back(x);
        at = end + 1;
    }
    return v;
}

// --crop, --clip (repeatable) and --slab as render cuts; InputError naming the option, the value and
// what it takes.
Cuts parseCuts(const Opts& o) {
    Cuts c;
    if (!o.crop.empty()) {
        const auto v = parseNumbers(o.crop, 6, ":,:,:");
        if (!v) throw InputError("--crop '" + o.crop + "' is not X0:X1,Y0:Y1,Z0:Z1 (six finite numbers, mm in LPS patient coordinates)");
        c.crop = CropBox{{(*v)[0], (*v)[2], (*v)[4]}, {(*v)[1], (*v)[3], (*v)[5]}};
        for (int d = 0; d < 3; ++d)
            if (!(c.crop->lo[d] <= c.crop->hi[d]))
                throw InputError("--crop '" + o.crop + "': the " + std::string(1, "XYZ"[d]) + " range " + formatNumber(c.crop->lo[d]) +
                                 ":" + formatNumber(c.crop->hi[d]) + " mm is empty; expected LOW:HIGH with LOW <= HIGH");
    }
    if (o.clips.size() > size_t(kMaxClipPlanes))
        throw InputError("--clip given " + std::to_string(o.clips.size()) + " times; at most " + std::to_string(kMaxClipPlanes) + " clip planes");
    for (const std::string& text : o.clips) {
        const auto v = parseNumbers(text, 4, ",,,");
        if (!v) throw InputError("--clip '" + text + "' is not NX,NY,NZ,D (four finite numbers: keep NX·x + NY·y + NZ·z >= D, mm in LPS)");
        if ((*v)[0] == 0 && (*v)[1] == 0 && (*v)[2] == 0)
            throw InputError("--clip '" + text + "': the normal NX,NY,NZ is zero; expected a non-zero vector");
        c.clips.push_back({{(*v)[0], (*v)[1], (*v)[2]}, (*v)[3]});
    }
    if (!o.slab.empty()) {
        const auto v = parseNumbers(o.slab, 4, ",,:");
        if (!v) throw InputError("--slab '" + o.slab + "' is not X,Y,Z:THICKNESS (four finite numbers, mm in LPS patient coordinates)");
        if (!((*v)[3] > 0)) throw InputError("--slab '" + o.slab + "': thickness " + formatNumber((*v)[3]) + " mm; expected > 0 mm");
        c.slab = Slab{{(*v)[0], (*v)[1], (*v)[2]}, (*v)[3], std::nullopt};
    }
    checkCuts(c);
    return c;
}

// report.json's record of the cuts (empty object: none).
nlohmann::json cutsJson(const Cuts& c, const Vec3& viewDir) {
    nlohmann::json j = nlohmann::json::object();
    if (c.crop) j["crop_mm"] = {{"lo", c.crop->lo}, {"hi", c.crop->hi}};
    if (!c.clips.empty()) {
        nlohmann::json clips = nlohmann::json::array();
        for (const HalfSpace& h : c.clips) clips.push_back({{"normal", h.normal}, {"offset", h.offset}});
        j["clip"] = clips;
    }
    if (c.slab) j["slab"] = {{"centre_mm", c.slab->centre}, {"thickness_mm", c.slab->thickness_mm}, {"normal", c.slab->normal.value_or(viewDir)}};
    return j;
}

// The user TF that selects the focus for focus-context: a JND ramp over LO … HI (value units), zero
// elsewhere; without --focus, from the Otsu threshold of the value histogram to the maximum.
TransferFunction focusSelection(const Opts& o, const DerivedFields& f, const DisplayProfile& p) {
    double lo = 0, hi = 0;
    if (!o.focus.empty()) {
        if (std::sscanf(o.focus.c_str(), "%lf:%lf", &lo, &hi) != 2 || !(hi > lo))
            throw InputError("--focus '" + o.focus + "' is not LO:HI with LO < HI (value units)");
    } else {
        const auto r = contextGradientRange(f.histogram(Operand::Value, 256));  // Otsu of the values
        lo = r.lo;
        hi = f.field(Operand::Value).max;
        if (!(hi > lo)) hi = lo + 1;
    }
    TransferFunction user;
    user.operand = Operand::Value;
    const double w = 1e-6 * (hi - lo);
    user.level.points = {{lo - w, 0.0}, {lo, 1.0}, {hi, double(p.jndSteps())}, {hi + w, 0.0}};
    return user;
}

// --operator's help: every row of the operator table, "name: description".
std::string operatorHelp() {
    std::string help;
    for (const OperatorInfo& i : kOperators) help += std::string(help.empty() ? "" : "; ") + i.name + ": " + i.description;
    return help;
}

}  // namespace

// --tf's preset: empty for ramp, auto and focus-context; else a preset file, or the name of a user or
// built-in preset (`hdrvr presets list`). Throws InputError listing what --tf takes.
std::optional<Preset> presetForTf(const std::string& tf) {
    if (tf == "ramp" || tf == "auto" || tf == "focus-context") return std::nullopt;
    if (std::error_code ec; fs::exists(tf, ec)) return loadPreset(tf);
    std::vector<std::string> problems;
    const std::vector<PresetEntry> all = listPresets(app::presetFolders(), &problems);
    if (const PresetEntry* e = findPreset(all, tf)) return e->preset;
    std::vector<std::string> names{"ramp", "auto", "focus-context"};
    std::string list;
    for (const PresetEntry& e : all) {
        names.push_back(e.preset.name);
        list += (list.empty() ? "" : ", ") + e.preset.name;
    }
    throw InputError("--tf '" + tf + "' is not ramp, auto, focus-context, a preset file or a preset's name" +
                     didYouMean(fs::path(tf).stem().string(), names) + "; presets (hdrvr presets list): " + list);
}

void addRenderCommand(CLI::App& app, Registry& r) {
    auto o = std::make_shared<Opts>();
    auto* sub = app.add_subcommand("render", "Render a CT volume to absolute luminance with a JND-space transfer function, "
                                             "and present it on a display");
    sub->add_option("input", o->input, "DICOM folder/DICOMDIR/file, NRRD (.nrrd/.nhdr) or Stanford CT head folder; "
                                       "none: the built-in CT head phantom through the DICOM importer");
    sub->add_option("--series", o->series, "DICOM series to render: UID or index (default: the largest intact CT volume)");
    sub->add_option("--raw", o->raw, "Raw volume FILE:WxHxD:TYPE[:SXxSYxSZ] (TYPE uint8, uint16le/be, int16le/be, float32le; .gz ok)");
    sub->add_option("--operator", o->op, operatorHelp())->capture_default_str();
    sub->add_option("--tf", o->tf, "ramp (JND-linear), auto (JND histogram equalization), focus-context, a preset's name (hdrvr presets list; its operator unless --operator is given) or PRESET.json")
        ->capture_default_str();
    sub->add_option("--profile,-p", o->profile, "Display profile name or JSON file")->capture_default_str();
    sub->add_option("--out,-o", o->out,
                    "Output folder, written as one set: a new or empty folder, or an earlier render result (replaced whole)")
        ->capture_default_str();
    sub->add_flag("--show-phi", o->showPhi, "Store the input's path in report.json (folder names may carry patient names)");
    sub->add_flag("--overwrite", o->overwrite, "Write into an output folder that holds other files (same-named files are replaced)");
    sub->add_option("--size", o->size, "Image size WIDTHxHEIGHT")->capture_default_str();
    sub->add_option("--azimuth", o->azimuth, "Degrees about the superior axis; 0 with elevation 0 is the anterior view (facing the patient: the patient's "
                                             "left on the image's right, superior up); positive moves the viewer towards the patient's left")->capture_default_str();
    sub->add_option("--elevation", o->elevation, "Degrees towards superior")->capture_default_str();
    sub->add_option("--zoom", o->zoom, "1 fits the volume")->capture_default_str();
    sub->add_flag("--perspective", o->perspective, "Perspective instead of orthographic projection");
    sub->add_option("--step", o->step, "Ray step in units of the smallest voxel spacing")->capture_default_str();
    sub->add_flag("--plain", o->plain, "Plain sampling instead of pre-integrated transfer functions");
    sub->add_flag("--no-split", o->noSplit, "Do not cut steps at the planes through voxel centres (faster, less accurate on sharp data)");
    sub->add_flag("--cubic", o->cubic,
                  "Take each voxel cell whole from the cubic trilinear interpolation is along the ray (exact maxima; DVR/sum "
                  "pre-integrated in sub-pieces); the viewer's full quality is --cubic --step 0.5 (max: with "
                  "--cubic-max-step 0.125). CPU renderer, scenes without shading, chroma or focus+context");
    sub->add_option("--cubic-max-step", o->cubicMaxStep,
                    "max with --cubic: the maximum over the samples the split step march takes at this step (voxels), "
                    "found from the cubic's cells, instead of the exact maximum (0); the viewer's full quality for max is "
                    "--cubic --cubic-max-step 0.125, the converged render's sampling")
        ->capture_default_str();
    sub->add_option("--reference-mm", o->reference, "Reference length D_ref in mm (0: dvr 10 mm, sum the volume diagonal)")
        ->capture_default_str();
    sub->add_flag("--sum-normalize-max", o->sumMax, "sum: scale the brightest pixel to the TF's top level instead of D_ref");
    sub->add_option("--shading", o->shading, "Phong shading limited to this many JNDs (0: off; default: the preset's, else off)")->capture_default_str();
    sub->add_option("--focus", o->focus, "focus-context: value range LO:HI of the focus (default: Otsu threshold … max)");
    sub->add_option("--context-budget", o->budget, "focus-context: JNDs reserved for context")->capture_default_str();
    sub->add_option("--crop", o->crop, "Keep the box X0:X1,Y0:Y1,Z0:Z1 (mm, LPS patient coordinates)");
    sub->add_option("--clip", o->clips, "Keep the half-space NX·x + NY·y + NZ·z >= D, given as NX,NY,NZ,D (mm, LPS; repeatable, at most 6)");
    sub->add_option("--slab", o->slab, "Keep a slab X,Y,Z:THICKNESS perpendicular to the viewing direction, centred on the patient point X,Y,Z (mm)");
    sub->add_option("--scene", o->scene,
                    "Render a saved scene (FILE.hdrvr.json, as the viewer's File > Save scene writes it): its study, operator, TF, "
                    "camera, size, cuts, display profile and quality, giving the viewer's image; every other option given beside "
                    "--scene overrides the scene's value (the flags --perspective, --plain and --sum-normalize-max can only "
                    "switch on; --crop, --clip and --slab each replace that kind of cut)");
    sub->add_option("--dicom-sc", o->dicomSc,
                    "Also write the rendering as a DICOM Secondary Capture (the 0-stop preview as 8-bit RGB) in the source "
                    "series' study, a new series; the input must be a DICOM series");
    sub->add_flag("--json", o->json, "Print report.json on stdout");
    // An unknown name is a usage error (exit 2); a renderer this build lacks, an input error (exit 3).
    sub->add_option("--renderer", o->renderer, app::renderers().help())
        ->check(CLI::IsMember(app::renderers().spellings()))
        ->capture_default_str();
    addFactorizationOption(sub, o->factorization);
    r.add(sub, [o, sub]() -> int {
        const auto given = [sub](const char* option) { return sub->get_option(option)->count() > 0; };
        // --scene: the saved scene's values wherever the command line gives none.
        const std::optional<Scene> scene = o->scene.empty() ? std::nullopt : std::optional<Scene>(loadScene(o->scene));
        std::vector<std::string> overridden;
        if (scene)
            for (const char* option : {"input", "--series", "--raw", "--operator", "--tf", "--profile", "--size", "--azimuth",
                                       "--elevation", "--zoom", "--perspective", "--step", "--plain", "--reference-mm",
                                       "--sum-normalize-max", "--shading", "--focus", "--context-budget", "--crop", "--clip",
                                       "--slab", "--renderer", "--factorization"})
                if (given(option)) overridden.emplace_back(option);
        const auto fromScene = [&](const char* option) { return scene && !given(option); };
        const auto profile = profileLibrary().load(fromScene("--profile") ? scene->profile : o->profile);
        const FactorizationMethod factorization = parseFactorizationMethod(fromScene("--factorization") ? scene->factorization : o->factorization);
        // --tf PRESET (a file or a preset's name) brings its operator, unless --operator names one.
        const bool sceneTf = fromScene("--tf");
        const std::optional<Preset> preset = sceneTf ? std::nullopt : presetForTf(o->tf);
        const bool operatorGiven = given("--operator");
        const Operator op = operatorGiven ? parseOperator(o->op) : preset ? preset->op : sceneTf ? scene->op : parseOperator(o->op);
        if (preset && preset->op != op)
            throw InputError("--tf " + o->tf + ": preset '" + preset->name + "' is for operator " + toString(preset->op) +
                             ", not " + o->op + " (leave out --operator to use the preset's)");
        if (sceneTf && scene->op != op)
            throw InputError("--operator " + o->op + ": the TF of scene '" + o->scene + "' is for operator " + toString(scene->op) +
                             " (leave out --operator, or give --tf too)");
        const auto [w, h] = fromScene("--size") ? std::pair{scene->camera.width, scene->camera.height} : parseImageSize(o->size);
        Cuts cuts = parseCuts(*o);
        if (scene) {  // each kind of cut from the scene unless the command line gives that kind
            if (!given("--crop")) cuts.crop = scene->settings.cuts.crop;
            if (!given("--clip")) cuts.clips = scene->settings.cuts.clips;
            if (!given("--slab")) cuts.slab = scene->settings.cuts.slab;
        }
        const bool sceneStudy = scene && !given("input") && !given("--raw") && !given("--series");
        const sources::LoadedVolume in =
            sceneStudy ? sources::loadStudy(scene->study.path, scene->study.series, scene->study.seriesUid, scene->study.studyUid,
                                            o->scene, app::cliProgress())
                       : sources::resolveVolume(o->input, o->raw, o->series, app::cliProgress());
        // A capture belongs to a study: without a DICOM source there is no patient or study to file it
        // under, and a made-up one would put a patient into the archive who does not exist.
        if (!o->dicomSc.empty() && in.dicomInstance.empty())
            throw InputError("--dicom-sc " + o->dicomSc + ": the input is not a DICOM series (" +
                             (o->input.empty() && o->raw.empty() ? std::string("the built-in phantom; write it with hdrvr phantom --out DIR and render DIR")
                                                                 : std::string("NRRD, raw or Stanford volumes have no study")) +
                             "); a Secondary Capture is filed in the study of the series it was rendered from");
        // A thick-slab preset's slab, centred on the volume, unless --slab places one.
        if (preset && preset->slab_mm && !cuts.slab) cuts.slab = Slab{volumeCentre(*in.volume), *preset->slab_mm, std::nullopt};
        // The steps below report no progress of their own (a Stanford head or NRRD read, the derived
        // fields, the tables): a cancel is looked for between them, so it is heard within a second.
        app::throwIfCancelled();
        if (!in.warnings.empty()) app::clearCliProgress();
        for (const auto& warning : in.warnings) std::cerr << "hdrvr: warning: " << warning << "\n";
        // Refuses an unusable output folder before the work, and keeps the earlier result intact
        // until the new one is complete.
        OutputSet output(o->out, "render", o->overwrite);
        DerivedFields fields(in.volume);
        const Operand operand = operandOf(op);

        BindOptions bo = scene ? scene->bind : BindOptions{};
        if (!scene || given("--reference-mm")) bo.reference_mm = o->reference;
        if (o->sumMax) bo.sum_normalization = SumNormalization::ImageMax;
        TransferFunction tf;
        std::string tfName = o->tf;
        bool equalizeProjected = false;
        if (sceneTf) {
            // The viewer's user TF on this display (rescaled by its JND budget if --profile names
            // another), with focus+context applied as the viewer's render worker applies it.
            tf = scene->levelsFor(profile.jndSteps());
            const std::optional<double> budget = given("--context-budget") ? std::optional<double>(o->budget) : scene->budgetFor(profile.jndSteps());
            if (budget && kindOf(op) != OperatorKind::Max && operand == Operand::Value) {
                FocusContextOptions fo;
                fo.budget_jnd = *budget;
                fo.focus_range = scene->focus_range;
                tf = focusContextRemap(tf, fields, profile, fo);
            }
            tfName = scene->preset.empty() ? "scene" : scene->preset;
        } else if (o->tf == "ramp") {
            tf = linearRamp(fields, operand, profile);
        } else if (o->tf == "auto") {
            if (kindOf(op) == OperatorKind::Max) {
                tf = linearRamp(fields, operand, profile);  // replaced after projection (image space)
                equalizeProjected = true;
            } else if (kindOf(op) == OperatorKind::Dvr && operand == Operand::Value) {
                // DVR: equalizing every voxel makes a white block; the DVR automatic TF (auto_tf.h).
                tf = dvrAutoTf(fields, profile).tf;
            } else {
                tf = jndHistogramEqualize(fields, operand, profile);
            }
        } else if (o->tf == "focus-context") {
            if (!operatorInfo(op).focus_context) {
                std::string valid;
                for (const OperatorInfo& i : kOperators)
                    if (i.focus_context) valid += std::string(valid.empty() ? "" : ", ") + i.name;
                throw InputError("--tf focus-context applies to " + valid + ", not " + o->op);
            }
            FocusContextOptions fo;
            fo.budget_jnd = o->budget;
            tf = focusContextRemap(focusSelection(*o, fields, profile), fields, profile, fo);
        } else {
            tf = preset->forDisplay(profile);
            if (preset->reference_mm > 0 && o->reference == 0) bo.reference_mm = preset->reference_mm;
            if (preset->context_budget_fraction) {
                FocusContextOptions fo;
                fo.budget_jnd = std::round(*preset->context_budget_fraction * profile.jndSteps());
                tf = focusContextRemap(tf, fields, profile, fo);
            }
            tfName = preset->name;
        }
        app::throwIfCancelled();
        RenderTables tables = bind(tf, profile, op, fields, bo);
        app::throwIfCancelled();

        Camera cam = scene ? scene->camera : Camera{};
        cam.width = w;
        cam.height = h;
        if (!fromScene("--azimuth")) cam.azimuth_deg = o->azimuth;
        if (!fromScene("--elevation")) cam.elevation_deg = o->elevation;
        if (!fromScene("--zoom")) cam.zoom = o->zoom;
        if (o->perspective) cam.projection = Camera::Projection::Perspective;
        RenderSettings rs = scene ? scene->settings : RenderSettings{};
        rs.progress = app::cliProgress();
        if (!fromScene("--step")) rs.step_voxels = o->step;
        if (o->plain) rs.preintegrate = false;
        if (o->noSplit) rs.split_at_cells = false;
        if (o->cubic) rs.cubic_cells = true;
        if (!fromScene("--cubic-max-step")) rs.cubic_max_step_voxels = o->cubicMaxStep;
        rs.cuts = cuts;
        if (!(o->shading >= 0) || !std::isfinite(o->shading))
            throw InputError("--shading " + formatNumber(o->shading) + " JND; expected a finite limit >= 0 (0: off)");
        // A preset's shading applies unless --shading says otherwise (--shading 0 turns it off).
        const double shading = preset && sub->get_option("--shading")->count() == 0 ? preset->shadingLimitJnd(profile) : o->shading;
        if (!fromScene("--shading")) {  // a scene's shading stays as saved unless --shading is given
            rs.shading.enabled = shading > 0;
            if (shading > 0) rs.shading.limit_jnd = shading;
        }
        const auto renderer = app::renderers().make(fromScene("--renderer") ? scene->renderer : o->renderer);
        RenderResult res = renderer->render(fields, tables, cam, rs);
        if (equalizeProjected) {
            tf = jndHistogramEqualizeProjected(res, operand, profile);
            tables = bind(tf, profile, op, fields, bo);
            res.luminance = applyMaxTf(res, tables);
        }

        // Finite input within the documented bounds gives finite pixels; should a value still
        // overflow, no image that looks valid is written.
        if (const auto bad = std::find_if(res.luminance.data.begin(), res.luminance.data.end(), [](float v) { return !std::isfinite(v); });
            bad != res.luminance.data.end()) {
            const auto i = static_cast<size_t>(bad - res.luminance.data.begin());
            const auto count = std::count_if(bad, res.luminance.data.end(), [](float v) { return !std::isfinite(v); });
            throw InputError("render: " + std::to_string(count) + " pixels of the luminance image are not finite (the first at x " +
                             std::to_string(i % static_cast<size_t>(res.luminance.width)) + ", y " +
                             std::to_string(i / static_cast<size_t>(res.luminance.width)) +
                             "): the volume's values or the profile overflow the render; nothing was written");
        }
        const fs::path dir = output.staging();
        std::string text;
        {
            Image rgb;
            if (!res.a_star.empty()) rgb = labChromaToLinearRgb(res.luminance, res.a_star, res.b_star, tables.peak_cd_m2);
            writeExr(dir / "luminance.exr", res.luminance, rgb.empty() ? nullptr : &rgb);
            PresentOptions po;
            po.progress = rs.progress;
            po.factorization = factorization;
            const DisplayFrame frame = presentFrame(res.luminance, profile, po);
            printDisplayWarnings(frame);
            text = writeDisplayFrame(frame, profile, dir, rs.progress);
            nlohmann::json report = nlohmann::json::parse(text);
            nlohmann::json files = report["files"];
            files.push_back("luminance.exr");
            writeExposurePreviews(res.luminance, dir, "preview", files, rs.progress);
            writeFileAtomically(dir / "tf.json", transferFunctionToJson(tf, op, profile, tables) + "\n");
            files.push_back("tf.json");
            const Histogram hist = fields.histogram(operand, 256);
            const LinePlot plot = plotTfOverHistogram(hist, tf, tables.level_max, in.volume->modality == "CT" ? "HU" : "STORED UNITS");
            writePng8(dir / "tf_histogram.png", plot.width(), plot.height(), 3, plot.render());
            files.push_back("tf_histogram.png");
            report["files"] = files;
            const JndUsage use = jndUsage(res.luminance, profile);
            report["input"] = sources::reportSource(in, o->showPhi);
            nlohmann::json warnings = in.warnings;
            for (const auto& warning : frame.warnings) warnings.push_back(warning);
            report["warnings"] = warnings;
            report["render"] = {
                {"renderer", renderer->name()},
                {"operator", toString(op)},
                {"tf", tfName},
                {"seconds", res.seconds},
                {"step_mm", res.step_mm},
                {"steps", res.samples},
                {"skipped_steps", res.skipped_samples},
                {"preintegrated", rs.preintegrate && operatorInfo(op).preintegrable && !tables.context},
                {"cubic_cells", rs.cubic_cells},
                {"cubic_max_step_voxels", rs.cubic_max_step_voxels},
                {"reference_mm", tables.reference_mm},
                {"shading_jnd", rs.shading.enabled ? rs.shading.limit_jnd : 0.0},
                {"clipped_pixels", res.clipped_pixels},
                {"volume", {{"dims", in.volume->dims}, {"spacing_mm", in.volume->spacing_mm}}},
                {"camera", {{"width", w}, {"height", h}, {"azimuth_deg", cam.azimuth_deg}, {"elevation_deg", cam.elevation_deg},
                            {"zoom", cam.zoom}, {"fov_deg", cam.fov_deg},
                            {"projection", cam.projection == Camera::Projection::Perspective ? "perspective" : "orthographic"}}},
                {"cuts", cutsJson(cuts, CameraRig(cam, *in.volume).forward())},
                {"jnd_min", profile.jndMin().value},
                {"jnd_max", profile.jndMax().value},
                {"jnd_steps", profile.jndSteps()},
                {"jnd_used", {{"level_min", use.level_min}, {"level_max", use.level_max}, {"span_jnd", use.span_jnd},
                              {"distinct_levels", use.distinct_levels},
                              {"fraction_of_display", use.span_jnd / profile.jndSteps()}}},
            };
            if (scene)
                report["render"]["scene"] = {{"file", o->scene}, {"overridden", overridden},
                                             {"tone_map", scene->tone_map}, {"exposure_stops", scene->exposure_stops}};
            if (o->tf == "auto" && !sceneTf) {
                // The render keeps the exact equalization (the paper's); the viewer offers the editable
                // curve of at most kEditableTfPoints points. How far that one is from this one, in JND:
                const SimplifiedCurve editable = simplifyCurve(tf.level, kEditableTfPoints);
                report["render"]["equalization"] = {{"points", tf.level.points.size()},
                                                    {"editable_points", editable.curve.points.size()},
                                                    {"editable_max_jnd", editable.max_jnd},
                                                    {"editable_mean_jnd", editable.mean_jnd}};
            }
            text = jsonText(report) + "\n";
            writeFileAtomically(dir / "report.json", text);
        }
        if (!o->dicomSc.empty()) {
            const DriveImage preview = exposurePreview(res.luminance, 0.0);
            const std::vector<std::uint8_t> grey = to8bit(preview);
            dicom::SecondaryCaptureInput sc;
            sc.sourceInstance = in.dicomInstance;
            sc.parameters = {toString(op), tfName, profile.name(), profile.jndSteps(), 0.0};
            sc.softwareVersion = "hdrvr " HDRVR_VERSION;
            sc.width = preview.width;
            sc.height = preview.height;
            sc.rgb.resize(grey.size() * 3);
            for (size_t i = 0; i < grey.size(); ++i) sc.rgb[3 * i] = sc.rgb[3 * i + 1] = sc.rgb[3 * i + 2] = grey[i];
            dicom::writeSecondaryCapture(sc, o->dicomSc);
        }
        output.commit(app::cliProgress());
        if (o->json) {
            std::cout << text;
        } else {
            const JndUsage use = jndUsage(res.luminance, profile);
            std::cout << std::fixed << std::setprecision(3) << "render " << in.source << " " << toString(op) << " tf " << tfName
                      << " → " << output.target().string() << "/\n  " << w << "x" << h << " in " << res.seconds << " s, " << res.samples
                      << " steps (" << res.skipped_samples << " skipped), step " << res.step_mm << " mm\n"
                      << std::setprecision(1) << "  uses " << use.span_jnd << " of " << profile.jndSteps() << " JNDs of "
                      << profile.name() << " (levels " << use.level_min << " … " << use.level_max << ", "
                      << use.distinct_levels << " distinct)\n";
        }
        return kOk;
    });
}

}  // namespace hdrvr::cli
