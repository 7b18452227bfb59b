// hdrvr bench render: the CPU reference renderer against VTK's own ray casters on the Stanford CT head
// (256×256×113) at 512×512, DVR and max-value, same camera and step, in one run: times, ratios, and each
// one's JND error against a converged reference (ours at step 1/8 voxel, pre-integrated, no early
// termination; within 0.05 JND p99 of step 1/32 in bench accuracy), and a cropped DVR row (ours and
// the GPU path against the reference cropped the same way). Then the lossless search
// (app/bench_lossless.h): per operator, our fastest setting within 1 JND p99 and 5 JND max of the
// reference over a grid of views, against VTK's fixed-point mapper over the same views. Any volume
// `hdrvr render` takes can stand in for the head (--volume). VTK peers need an X server (run under
// `xvfb-run -a`); without one, or without VTK, only our figures are printed.
#include "app/bench_lossless.h"
#include "app/bench_scene.h"
#include "app/cli.h"
#include "app/progress_line.h"
#include "app/render_input.h"
#include "app/renderers.h"
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "hdr/perception/jnd_error.h"
#include "core/output_set.h"
#include "hdr/display/tone_map.h"
#include "core/parallel.h"
#include "app/sources/volume_source.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/cpu/cubic_batch.h"
#include "render/io/raw_volume.h"
#ifdef HDRVR_HAVE_VTK
#include "render/vtk/vtk_raycaster.h"
#include "render/vtk/vtk_renderer.h"
#endif

#include <map>
#include <optional>
#include <memory>

#include <iomanip>
#include <iostream>
#include <sstream>

namespace hdrvr::cli {

void addBenchRenderCommand(CLI::App& bench, Registry& r) {
    struct Opts {
        std::string profile = "hdr-projector-2700", volume, views = "8x2", errorViews, only;
        std::vector<std::string> operators{"dvr", "max-value", "sum-value", "sum-gradient", "sum-product"};
        int size = 512, reps = 3;
        double step = 1.0;  // VTK's default SampleDistance is 1 (mm; the head's smallest spacing is 1 mm)
        bool json = false, noVtk = false, overwrite = false;
        std::string dump;
    };
    auto o = std::make_shared<Opts>();
    o->volume = std::string(HDRVR_SHARED_DATA) + "/vol_stanford_cthead";
    auto* sub = bench.add_subcommand(
        "render", "CPU reference vs VTK's CPU and GPU ray casters: time and JND error (CT head), and the lossless search over views");
    sub->add_option("--profile,-p", o->profile, "Display profile the errors are measured on")->capture_default_str();
    sub->add_option("--volume,--head", o->volume,
                    "What to render: anything hdrvr render takes (DICOM folder, NRRD, Stanford CT head folder) or 'builtin' "
                    "(the built-in phantom through the importer). The Stanford head gets its hand-made DVR TF in raw "
                    "levels, any other volume the viewer's automatic DVR TF")
        ->capture_default_str();
    sub->add_option("--size", o->size, "Image size (square)")->capture_default_str();
    sub->add_option("--step", o->step, "Shared step in voxels (of the smallest spacing)")->capture_default_str();
    sub->add_option("--reps", o->reps, "Timing repetitions for our renderer (median)")->capture_default_str();
    sub->add_flag("--no-vtk", o->noVtk, "Skip the VTK peers");
    sub->add_option("--dump", o->dump,
                    "Write every image (EXR + 8-bit preview) into this folder, as one set: a new or empty folder, or an "
                    "earlier bench render dump (replaced whole)");
    sub->add_flag("--overwrite", o->overwrite, "Write --dump into a folder that holds other files (same-named files are replaced)");
    sub->add_option("--views", o->views,
                    "lossless: views AZxEL, AZ azimuths from 0 degrees evenly spaced, at elevations 10, 40, 70 degrees (the first EL); "
                    "each setting's time is the median over them")
        ->capture_default_str();
    sub->add_option("--error-views", o->errorViews,
                    "lossless: how many of the views the error is measured on ('all' or N: spread over the azimuths, "
                    "alternating elevations; default 4, or all when there are fewer; the references at 1/8 voxel are the "
                    "slow part). Error: mean over all their pixels, p99 of the worst view, max of the worst pixel");
    sub->add_option("--operators", o->operators, "lossless: the operators searched")->capture_default_str()->delimiter(',');
    sub->add_option("--only", o->only, "Run only the lossless search or only the single-view rows")
        ->check(CLI::IsMember({"lossless", "rows"}));
    sub->add_flag("--json", o->json, "Print one JSON object");
    r.add(sub, [o]() -> int {
        const ViewGrid viewGrid = parseViewGrid(o->views, "--views");
        const int viewCount = viewGrid.azimuths * viewGrid.elevations;
        int errorViewCount = o->errorViews.empty() ? std::min(4, viewCount) : viewCount;
        if (!o->errorViews.empty() && o->errorViews != "all") {
            std::size_t used = 0;
            try {
                errorViewCount = std::stoi(o->errorViews, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != o->errorViews.size())
                throw UsageError("--error-views '" + o->errorViews + "': expected 'all' or a number of views");
        }
        const std::vector<std::size_t> errorViews = spreadViews(viewGrid, errorViewCount, "--error-views");
        const bool runRows = o->only != "lossless", runLossless = o->only != "rows";
        const auto profile = profileLibrary().load(o->profile);
        const ProgressCallback progress = app::cliProgress();
        const sources::LoadedVolume in = sources::resolveVolume(o->volume == "builtin" ? "" : o->volume, "", {}, progress);
        const bool stanfordHead = o->volume != "builtin" && isStanfordCtHeadFolder(o->volume);
        std::optional<OutputSet> dump;
        if (!o->dump.empty()) dump.emplace(o->dump, "bench-render", o->overwrite);
        DerivedFields fields(in.volume);
        // The hand-made TF fits the Stanford head's raw levels only; other data (HU) get the TF the
        // viewer's first image uses.
        std::string dvrTfLabel = "Stanford head, raw levels 900..1600";
        TransferFunction dvr;
        if (stanfordHead) {
            dvr = stanfordHeadDvrTf(profile);
        } else {
            const DvrAutoTf a = dvrAutoTf(fields, profile);
            dvr = a.tf;
            std::ostringstream l;
            l << "automatic DVR TF (Otsu thresholds " << a.t1 << ", " << a.t2 << ")";
            dvrTfLabel = l.str();
        }
        Camera cam;
        cam.width = cam.height = o->size;
        cam.azimuth_deg = 30;
        cam.elevation_deg = 10;
        const size_t volumeBytes = in.volume->hu.size() * sizeof(float);
        nlohmann::json rows = nlohmann::json::array();
        const std::unique_ptr<VolumeRenderer> ours = app::renderers().make(kCpuRaycasterName);
#ifdef HDRVR_HAVE_VTK
        // Our GPU path: one renderer (one context, shaders compiled once per operator).
        const bool vtkPeers = !o->noVtk && vtkDisplayAvailable();
        std::unique_ptr<VtkGpuRenderer> gpuPath;
        if (vtkPeers && runRows) gpuPath = std::make_unique<VtkGpuRenderer>();
#endif
        // The progress line counts settings, per operator: the reference, our ten, the GPU path's
        // three and VTK's two mappers (those skipped count as done at once). Each render moves the
        // line within its setting's share.
        // The cropped DVR case: the reference and our default quality, and the GPU path's.
        int settings = 1 + 10, croppedSettings = 1 + 1;
#ifdef HDRVR_HAVE_VTK
        if (gpuPath) {
            settings += 3 + 2;
            croppedSettings += 1;
        }
#endif
        const int total = runRows ? 2 * settings + croppedSettings : 0;
        int started = 0;
        const auto nextSetting = [&]() {
            if (progress && !progress("bench render", started, total, "settings")) throw Cancelled();
            return started++;
        };
        const auto renderPart = [&](int setting, int rep, int reps) {
            return progressPart(progress, ProgressReport::counted("bench render", setting, total, "settings"),
                                (setting + double(rep) / reps) / total, (setting + double(rep + 1) / reps) / total);
        };
        nlohmann::json gpuVsCpu = nlohmann::json::array();
        // Cropped DVR: the head's right half (patient x below the centre + 0.37 mm) above 20.3 mm under
        // its centre, faces off the voxel grid, seen from the same camera; its error against the
        // reference cropped the same way.
        const Vec3 centre = volumeCentre(*in.volume);
        Cuts crop;
        crop.crop = CropBox{{-1e4, -1e4, centre[2] - 20.3}, {centre[0] + 0.37, 1e4, 1e4}};
        struct OpCase { Operator op; TransferFunction tf; Cuts cuts; };
        std::vector<OpCase> rowCases;
        if (runRows)
            rowCases = {OpCase{Operator::Dvr, dvr, {}}, OpCase{Operator::MaxValue, benchTransferFunction(Operator::MaxValue, fields, profile, dvr), {}},
                        OpCase{Operator::Dvr, dvr, crop}};
        for (const OpCase& c : rowCases) {
            const RenderTables t = bind(c.tf, profile, c.op, fields);
            const bool cropped = !c.cuts.empty();
            RenderSettings refS = convergedReferenceSettings();
            refS.cuts = c.cuts;
            refS.progress = renderPart(nextSetting(), 0, 1);
            const RenderResult ref = ours->render(fields, t, cam, refS);
            auto add = [&](const std::string& who, const std::string& setting, const RenderResult& res, double first) {
                const JndErrorStats e = compareInJnd(res.luminance, ref.luminance);
                if (dump) {
                    const std::string stem = std::string(toString(c.op)) + "_" + std::to_string(rows.size());
                    writeExr(dump->path(stem + ".exr"), res.luminance);
                    const DriveImage d = toneMapLogLinear(res.luminance, profileLibrary().load("lcd-desktop-300"), 0);
                    writePng8(dump->path(stem + ".png"), d.width, d.height, 1, to8bit(d));
                }
                rows.push_back({{"operator", toString(c.op)}, {"renderer", who}, {"setting", (cropped ? "cropped, " : "") + setting},
                                {"cropped", cropped},
                                {"seconds", res.seconds}, {"cpu_seconds", res.cpu_seconds}, {"first_frame_seconds", first},
                                {"samples", res.samples}, {"skipped_samples", res.skipped_samples},
                                {"jnd_error", {{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"nonfinite", e.nonfinite}}}});
            };
            std::map<std::string, RenderResult> oursBySetting;
            // Ours at the shared step, at the default quality, and coarser (to find the setting that is
            // at least as accurate as VTK's and faster).
            for (const auto& [label, stepV, pre, split] :
                 {std::tuple{"shared step", o->step, false, true}, std::tuple{"shared step, pre-int.", o->step, true, true},
                  std::tuple{"shared step, no split", o->step, true, false},
                  std::tuple{"default quality", RenderSettings{}.step_voxels, true, true},
                  std::tuple{"coarse", 2.0, true, true}, std::tuple{"coarse, no split", 2.0, true, false},
                  std::tuple{"coarse, no split", 3.0, true, false}, std::tuple{"coarse, no split", 4.0, true, false},
                  std::tuple{"coarse, no split, plain", 3.0, false, false}, std::tuple{"coarse, no split, plain", 4.0, false, false}}) {
                if (cropped && std::string(label) != "default quality") continue;
                const int setting = nextSetting();
                RenderSettings s;
                s.cuts = c.cuts;
                s.step_voxels = stepV;
                s.preintegrate = pre;
                s.split_at_cells = split;
                // Max ignores pre-integration: its "pre-int." and "plain" rows would repeat others.
                if (!operatorInfo(c.op).preintegrable && ((pre && std::string(label) == "shared step, pre-int.") ||
                                              std::string(label).find("plain") != std::string::npos))
                    continue;
                std::vector<RenderResult> runs;
                const int reps = std::max(1, o->reps);
                for (int i = 0; i < reps; ++i) {
                    s.progress = renderPart(setting, i, reps);
                    runs.push_back(ours->render(fields, t, cam, s));
                }
                std::sort(runs.begin(), runs.end(), [](const RenderResult& a, const RenderResult& b) { return a.seconds < b.seconds; });
                add(ours->name(), std::string(label) + " (" + std::to_string(stepV).substr(0, 5) + " voxel)", runs[runs.size() / 2], 0);
                oursBySetting[label] = runs[runs.size() / 2];
            }
#ifdef HDRVR_HAVE_VTK
            for (const auto& [label, stepV, pre] : {std::tuple{"shared step", o->step, false},
                                                    std::tuple{"shared step, pre-int.", o->step, true},
                                                    std::tuple{"default quality", RenderSettings{}.step_voxels, true}}) {
                if (!gpuPath) break;
                if (cropped && std::string(label) != "default quality") continue;
                const int part = nextSetting();
                // Max ignores pre-integration: its "pre-int." and "plain" rows would repeat others.
                if (!operatorInfo(c.op).preintegrable && ((pre && std::string(label) == "shared step, pre-int.") ||
                                              std::string(label).find("plain") != std::string::npos))
                    continue;
                RenderSettings s;
                s.step_voxels = stepV;
                s.preintegrate = pre;
                s.cuts = c.cuts;
                const int reps = std::max(1, o->reps);
                s.progress = renderPart(part, 0, reps + 1);
                const double first = gpuPath->render(fields, t, cam, s).seconds;  // includes the shader build
                std::vector<RenderResult> runs;
                for (int i = 0; i < reps; ++i) {
                    s.progress = renderPart(part, i + 1, reps + 1);
                    runs.push_back(gpuPath->render(fields, t, cam, s));
                }
                std::sort(runs.begin(), runs.end(), [](const RenderResult& a, const RenderResult& b) { return a.seconds < b.seconds; });
                const RenderResult& res = runs[runs.size() / 2];
                const std::string setting = std::string(label) + " (" + std::to_string(stepV).substr(0, 5) + " voxel)";
                const std::string what = (cropped ? "cropped, " : "") + setting;
                add(gpuPath->name() + " (" + gpuPath->glRenderer().substr(0, 18) + ")", setting, res, first);
                // Against our CPU renderer at the same settings (the GPU path's bound: ≤ 1 JND p99, ≤ 3 JND max).
                const JndErrorStats e = compareInJnd(res.luminance, oursBySetting[label].luminance);
                gpuVsCpu.push_back({{"operator", toString(c.op)}, {"setting", what}, {"gpu_seconds", res.seconds},
                                    {"cpu_seconds", oursBySetting[label].seconds},
                                    {"jnd_error", {{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"nonfinite", e.nonfinite}}}});
            }
            if (vtkPeers && !cropped) {  // (VTK's mappers have no cuts of this kind here)
                for (auto m : {VtkRaycaster::Mapper::FixedPointCpu, VtkRaycaster::Mapper::Gpu}) {
                    nextSetting();  // VTK's mappers report no progress of their own
                    VtkRaycaster peer(m, 5);
                    RenderSettings s;
                    s.step_voxels = o->step;
                    const RenderResult res = peer.render(fields, t, cam, s);
                    add(peer.name(), "shared step (" + std::to_string(o->step).substr(0, 5) + " voxel)", res, peer.firstFrameSeconds());
                }
            }
#endif
        }
        if (runRows && progress && !progress("bench render", total, total, "settings")) throw Cancelled();
        nlohmann::json lossless;
        if (runLossless) {
            std::vector<LosslessOperator> ops;
            for (const std::string& name : o->operators) {
                const Operator op = parseOperator(name);
                ops.push_back({op, benchTransferFunction(op, fields, profile, dvr),
                               kindOf(op) == OperatorKind::Dvr ? dvrTfLabel : std::string("JND-linear ramp over the ") + toString(operandOf(op))});
            }
            LosslessOptions lo;
            lo.views = gridViews(viewGrid, o->size);
            lo.error_views = errorViews;
#ifdef HDRVR_HAVE_VTK
            lo.vtk = vtkPeers;
#endif
            lo.no_vtk_reason = o->noVtk ? "--no-vtk" : "no X display or built without VTK (run under xvfb-run -a)";
            lossless = benchLossless(fields, profile, ops, lo, progress);
        }
        // Memory of our own structures beyond the volume: derived fields computed + macro cells.
        size_t own = 0;
        for (Operand op : {Operand::Value, Operand::Gradient, Operand::Product})
            // Per render the ray caster adds, per macro cell, a distance byte (DVR/sum) or its coarse
            // block's maximum (max), and the coarse maxima: at most 1 + 4 + 4/64 bytes a cell.
            if (fields.computed(op))
                own += fields.field(op).ownedBytes() + fields.macroCells(op).min.size() * (2 * sizeof(float) + 1 + sizeof(float) + 1);
        bool vtkRan = std::any_of(rows.begin(), rows.end(), [](const nlohmann::json& j) {
            return j["renderer"].get<std::string>().rfind("vtk", 0) == 0;
        });
        if (runLossless)
            for (const auto& [op, e] : lossless.items()) vtkRan = vtkRan || !e["vtk_ms"].is_null();
        // The goal, per operator: our fastest setting whose JND error (mean and p99) is no higher
        // than VTK's CPU mapper's, and the time ratio against it (wall clock and CPU time). A setting
        // with a NaN/Inf pixel matches nothing (its figures cover only the finite pixels).
        nlohmann::json matched = nlohmann::json::array();
        for (const auto& peer : rows) {
            if (peer["renderer"] != "vtkFixedPointVolumeRayCastMapper") continue;
            const nlohmann::json* best = nullptr;
            for (const auto& j : rows)
                if (j["renderer"] == ours->name() && j["operator"] == peer["operator"] && !j["cropped"].get<bool>() &&
                    j["jnd_error"]["nonfinite"].get<size_t>() == 0 &&
                    j["jnd_error"]["p99"].get<double>() <= peer["jnd_error"]["p99"].get<double>() &&
                    j["jnd_error"]["mean"].get<double>() <= peer["jnd_error"]["mean"].get<double>() &&
                    (!best || j["seconds"].get<double>() < (*best)["seconds"].get<double>()))
                    best = &j;
            if (!best) continue;
            matched.push_back({{"operator", peer["operator"]}, {"setting", (*best)["setting"]},
                               {"seconds", (*best)["seconds"]}, {"vtk_seconds", peer["seconds"]},
                               {"speedup", peer["seconds"].get<double>() / std::max(1e-9, (*best)["seconds"].get<double>())},
                               {"cpu_speedup", peer["cpu_seconds"].get<double>() / std::max(1e-9, (*best)["cpu_seconds"].get<double>())},
                               {"p99", (*best)["jnd_error"]["p99"]}, {"vtk_p99", peer["jnd_error"]["p99"]}});
        }
        if (dump) dump->commit(progress);
        const std::string what = stanfordHead ? std::string("Stanford CT head") : sources::reportSource(in, false);
        nlohmann::json views = nlohmann::json::array(), errorViewsJson = nlohmann::json::array();
        const std::vector<Camera> cams = gridViews(viewGrid, o->size);
        for (const Camera& c : cams) views.push_back({{"azimuth", c.azimuth_deg}, {"elevation", c.elevation_deg}});
        for (std::size_t v : errorViews) errorViewsJson.push_back(views[v]);
        if (o->json) {
            nlohmann::json j = {{"profile", profile.name()}, {"size", o->size}, {"threads", workerCount()},
                                {"simd", cpu::simdLevelName(cpu::activeSimdLevel())}, {"rows", rows},
                                {"gpu_vs_cpu", gpuVsCpu}, {"equal_or_lower_error_vs_vtk_cpu", matched},
                                {"volume_bytes", volumeBytes}, {"renderer_bytes", own}, {"vtk", vtkRan},
                                {"volume", {{"source", what}, {"dims", in.volume->dims}, {"dvr_tf", dvrTfLabel}}}};
            if (runLossless) {
                j["lossless"] = lossless;
                j["lossless_views"] = {{"views", views}, {"error_views", errorViewsJson}};
            }
            printJson(j);
            return kOk;
        }
        std::cout << "bench render: " << what << " " << in.volume->dims[0] << "x" << in.volume->dims[1] << "x"
                  << in.volume->dims[2] << " at " << o->size << "x" << o->size << ", " << workerCount() << " threads, SIMD "
                  << cpu::simdLevelName(cpu::activeSimdLevel()) << "; JND error against ours at step 1/8 voxel (" << profile.name() << "); DVR TF: " << dvrTfLabel << "\n";
        if (runRows)
            std::cout << std::left << std::setw(11) << "operator" << std::setw(34) << "renderer" << std::setw(42) << "setting"
                      << std::right << std::setw(9) << "ms" << std::setw(9) << "cpu ms" << std::setw(9) << "mean" << std::setw(9)
                      << "p99" << std::setw(9) << "max" << "\n";
        for (const auto& j : rows)
            std::cout << std::left << std::setw(11) << j["operator"].get<std::string>() << std::setw(34)
                      << j["renderer"].get<std::string>() << std::setw(42) << j["setting"].get<std::string>() << std::right
                      << std::fixed << std::setprecision(1) << std::setw(9) << j["seconds"].get<double>() * 1e3 << std::setw(9)
                      << j["cpu_seconds"].get<double>() * 1e3 << std::setprecision(3) << std::setw(9)
                      << j["jnd_error"]["mean"].get<double>() << std::setw(9) << j["jnd_error"]["p99"].get<double>()
                      << std::setw(9) << j["jnd_error"]["max"].get<double>() << "\n";
        for (const auto& j : gpuVsCpu)
            std::cout << std::fixed << std::setprecision(3) << kVtkGpuName << " vs " << kCpuRaycasterName << ", " << j["operator"].get<std::string>()
                      << " " << j["setting"].get<std::string>() << ": p99 " << j["jnd_error"]["p99"].get<double>() << " max "
                      << j["jnd_error"]["max"].get<double>() << " JND; " << std::setprecision(1)
                      << j["gpu_seconds"].get<double>() * 1e3 << " ms vs " << j["cpu_seconds"].get<double>() * 1e3
                      << " ms (ratio " << std::setprecision(2)
                      << j["gpu_seconds"].get<double>() / std::max(1e-9, j["cpu_seconds"].get<double>()) << ")\n";
        for (const auto& j : matched)
            std::cout << std::fixed << std::setprecision(1) << "equal or lower error than vtkFixedPointVolumeRayCastMapper, "
                      << j["operator"].get<std::string>() << ": ours " << j["setting"].get<std::string>() << " "
                      << j["seconds"].get<double>() * 1e3 << " ms (p99 " << j["p99"].get<double>() << " JND) vs "
                      << j["vtk_seconds"].get<double>() * 1e3 << " ms (p99 " << j["vtk_p99"].get<double>() << " JND): "
                      << std::setprecision(2) << j["speedup"].get<double>() << "x wall, " << j["cpu_speedup"].get<double>()
                      << "x CPU time\n";
        if (!vtkRan && runRows)
            std::cout << "VTK peers not run: " << (o->noVtk ? "--no-vtk" : "no X display or built without VTK (run under xvfb-run -a)") << "\n";
        if (runLossless) {
            std::cout << std::defaultfloat << std::setprecision(6) << "lossless views: " << viewGrid.azimuths << " azimuths x " << viewGrid.elevations
                      << " elevations (azimuth 0.." << cams.back().azimuth_deg << ", elevation 10.." << cams.back().elevation_deg
                      << "); errors on " << errorViews.size() << " of them (azimuth/elevation";
            for (std::size_t v : errorViews) std::cout << " " << cams[v].azimuth_deg << "/" << cams[v].elevation_deg;
            std::cout << "; mean over all their pixels, p99 of the worst view, max of the worst pixel)\n";
            printLossless(lossless, std::cout);
        }
        std::cout << "renderer structures " << own / 1048576.0 << " MiB (derived fields it owns, macro cells, per-render skip tables) for a "
                  << volumeBytes / 1048576.0 << " MiB volume\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
