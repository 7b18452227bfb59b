// hdrvr bench present: how long the display processors take for a frame, per profile, and for the
// dual-modulation displays both factorizations (jnd-optimal, seetzen) on the same frames — the
// synthetic frame, a DVR of the built-in phantom and of the Stanford CT head — with their JND error.
#include "app/bench_util.h"
#include "app/cli.h"
#include "app/progress_line.h"
#include "app/render_input.h"
#include "hdr/display/dual_modulation.h"
#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "core/parallel.h"
#include "hdr/display/present.h"
#include "hdr/display/test_images.h"
#include "app/sources/volume_source.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/io/raw_volume.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <iomanip>
#include <iostream>

namespace hdrvr::cli {
namespace fs = std::filesystem;

namespace {

// What `hdrvr render INPUT --profile P --azimuth 30 --size N×N` renders (dvr, JND ramp, defaults).
Image renderDvr(const std::shared_ptr<Volume>& volume, const DisplayProfile& p, int size) {
    DerivedFields fields(volume);
    const RenderTables tables = bind(linearRamp(fields, Operand::Value, p), p, Operator::Dvr, fields, BindOptions{});
    Camera cam;
    cam.width = cam.height = size;
    cam.azimuth_deg = 30;
    CpuRaycaster rc;
    return rc.render(fields, tables, cam, RenderSettings{}).luminance;
}

}  // namespace

void addBenchPresentCommand(CLI::App& bench, Registry& r) {
    struct Opts {
        int width = 1920, height = 1080, repeat = 7, renderSize = 512, threads = 2;
        std::string head;
        bool json = false, noRenders = false;
    };
    auto o = std::make_shared<Opts>();
    o->head = std::string(HDRVR_SHARED_DATA) + "/vol_stanford_cthead";
    auto* sub = bench.add_subcommand("present", "Time dual-modulation factorization (jnd-optimal and seetzen), PQ encoding "
                                                "and sdr drive, with the JND error of what each display shows");
    sub->add_option("--width", o->width)->capture_default_str()->check(CLI::Range(1, 16384));
    sub->add_option("--height", o->height)->capture_default_str()->check(CLI::Range(1, 16384));
    sub->add_option("--repeat", o->repeat, "Runs per figure (the median is reported)")->capture_default_str()->check(CLI::Range(1, 1000));
    sub->add_option("--head", o->head, "Stanford CT head folder (rendered per dual-modulation profile)")->capture_default_str();
    sub->add_option("--render-size", o->renderSize, "Size of the phantom and CT head renders (square)")
        ->capture_default_str()->check(CLI::Range(16, 4096));
    sub->add_option("--threads", o->threads, "Worker threads (the 50 ms target is for 2; 0: all hardware threads)")
        ->capture_default_str()->check(CLI::Range(0, 1024));
    sub->add_flag("--no-renders", o->noRenders, "Only the synthetic frame (no phantom or CT head render)");
    sub->add_flag("--json", o->json);
    r.add(sub, [o]() -> int {
        const ScopedWorkerCount threads(static_cast<unsigned>(o->threads));
        const auto lib = profileLibrary();
        const Image img = syntheticTestImage("default", o->width, o->height);
        nlohmann::json rows = nlohmann::json::array();
        constexpr double kTargetMs = 50.0;  // factorization of a 1920×1080 frame under 50 ms on 2 cores
        const std::array<const char*, 4> names{"hdr-projector-2700", "hdr-led-8500", "hdr10-pq-1000", "lcd-medical-800"};
        const std::array<FactorizationMethod, 2> methods{FactorizationMethod::JndOptimal, FactorizationMethod::Seetzen};

        // The frames the factorizations are compared on, per dual-modulation profile.
        struct Frame { std::string name; Image luminance; };
        std::vector<std::pair<std::string, std::vector<Frame>>> renders;  // profile → rendered frames
        std::string headNote;
        const bool head = !o->noRenders && fs::is_directory(o->head) && isStanfordCtHeadFolder(o->head);
        if (!o->noRenders && !head)
            headNote = "CT head skipped: no Stanford CT head at " + o->head + " (--head FOLDER; the data is in shared/data)";
        const ProgressCallback progress = app::cliProgress();
        if (!o->noRenders) {
            const sources::LoadedVolume phantom = sources::loadBuiltInPhantom(progress);
            std::shared_ptr<Volume> ct;
            if (head) ct = sources::resolveVolume(o->head, "", {}, progress).volume;
            for (const char* name : names) {
                const auto p = lib.load(name);
                if (!displayProcessor(p).factorizes()) continue;
                std::vector<Frame> frames;
                if (progress && !progress("bench present: rendering", 0, 1, "")) throw Cancelled();
                frames.push_back({"phantom dvr", renderDvr(phantom.volume, p, o->renderSize)});
                if (ct) frames.push_back({"ct-head dvr", renderDvr(ct, p, o->renderSize)});
                renders.emplace_back(name, std::move(frames));
            }
        }
        if (!headNote.empty()) {
            app::clearCliProgress();
            std::cerr << "hdrvr: bench present: " << headNote << "\n";
        }

        // The progress line counts frames: each profile's runs, and per factorization of each
        // dual-modulation frame a warm-up and the steady-state runs.
        int frames = 0;
        for (const char* name : names) {
            const bool dm = displayProcessor(lib.load(name)).factorizes();
            frames += o->repeat + (dm ? int(methods.size()) * (1 + o->repeat) : 0);
        }
        for (const auto& [name, list] : renders) frames += int(list.size() * methods.size()) * (2 + o->repeat);
        int done = 0;
        const auto frameDone = [&] {
            if (progress && !progress("bench present", ++done, frames, "frames")) throw Cancelled();
        };
        if (!o->json)
            std::cout << "median of " << o->repeat << " runs, " << workerCount() << " threads; JND error of the simulated "
                      << "display image against the target luminance\n"
                      << std::left << std::setw(20) << "profile" << std::setw(24) << "frame" << std::setw(14) << "stage"
                      << std::right << std::setw(10) << "ms" << std::setw(10) << "/ 50 ms" << std::setw(10) << "cpu ms" << std::setw(10) << "mean"
                      << std::setw(10) << "p99" << std::setw(10) << "max" << std::setw(10) << "clipped" << "\n";
        const auto row = [&](const std::string& profile, const std::string& frame, const std::string& stage, double ms,
                             double cpu, const DisplayFrame& f, double totalMs) {
            const auto& e = f.jnd_error_stats;
            const double clipped = double(f.clipped_pixels) / double(std::max<size_t>(1, size_t(f.width) * f.height));
            rows.push_back({{"profile", profile}, {"frame", frame}, {"width", f.width}, {"height", f.height}, {"stage", stage},
                            {"ms", ms}, {"ratio_to_target", ms / kTargetMs}, {"cpu_ms", cpu < 0 ? nlohmann::json() : nlohmann::json(cpu)}, {"total_ms_with_error_map", totalMs},
                            {"jnd_error", {{"mean", e.mean}, {"p99", e.p99}, {"max", e.max}, {"nonfinite", e.nonfinite}}},
                            {"clipped_fraction", clipped}});
            if (o->json) return;
            app::clearCliProgress();  // the row goes where the line was
            std::cout << std::left << std::setw(20) << profile << std::setw(24) << frame << std::setw(14) << stage << std::right
                      << std::fixed << std::setprecision(2) << std::setw(10) << ms << std::setw(9) << ms / kTargetMs << "x";
            if (cpu < 0) std::cout << std::setw(10) << "-";
            else std::cout << std::setw(10) << cpu;
            std::cout << std::setw(10) << e.mean << std::setw(10) << e.p99 << std::setw(10) << e.max << std::setw(9)
                      << std::setprecision(1) << 100 * clipped << "%\n";
        };
        // Steady state of a display loop: one backlight model and reused buffers, frame after frame
        // (the first frame also pays for the model and for fresh memory pages).
        // Also the processor time (all threads) per run: on a shared machine the wall time grows with
        // the load beside it, the work does not; with T threads the wall time is at least cpu / T.
        double cpuMs = 0;
        const auto factorizationMs = [&](const DisplayProfile& p, const Image& target, FactorizationMethod m) {
            const BacklightModel model(p, target.width, target.height);
            Factorization fz;
            factorizeDualModulation(target, p, model, PresentOptions{}.dual_modulation_iterations, fz, m);  // warm-up
            frameDone();
            std::vector<double> ms, cpu;
            for (int i = 0; i < o->repeat; ++i) {
                const auto t0 = std::chrono::steady_clock::now();
                const std::clock_t c0 = std::clock();
                factorizeDualModulation(target, p, model, PresentOptions{}.dual_modulation_iterations, fz, m);
                cpu.push_back(1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC);
                ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                frameDone();
            }
            cpuMs = median(cpu);
            return median(ms);
        };
        const std::string synthetic = "synthetic " + std::to_string(o->width) + "x" + std::to_string(o->height);
        for (const char* name : names) {
            const auto p = lib.load(name);
            if (displayProcessor(p).factorizes()) {
                for (FactorizationMethod m : methods) {
                    PresentOptions po;
                    po.factorization = m;
                    std::vector<double> total;
                    DisplayFrame f;
                    for (int i = 0; i < o->repeat; ++i) {
                        f = presentFrame(img, p, po);
                        total.push_back(f.seconds_total * 1e3);
                        frameDone();
                    }
                    const double wall = factorizationMs(p, f.target, m);
                    row(name, synthetic, toString(m), wall, cpuMs, f, median(total));
                }
                continue;
            }
            std::vector<double> core, total;
            DisplayFrame f;
            for (int i = 0; i < o->repeat; ++i) {
                f = presentFrame(img, p);
                total.push_back(f.seconds_total * 1e3);
                core.push_back(f.seconds_factorize * 1e3);
                frameDone();
            }
            row(name, synthetic, displayProcessor(p).benchStage(), median(core), -1, f, median(total));  // no cpu figure: one stage of present
        }
        for (const auto& [name, list] : renders) {
            const auto p = lib.load(name);
            for (const Frame& fr : list)
                for (FactorizationMethod m : methods) {
                    PresentOptions po;
                    po.factorization = m;
                    const DisplayFrame f = presentFrame(fr.luminance, p, po);
                    frameDone();
                    const std::string label = fr.name + " " + std::to_string(fr.luminance.width) + "²";
                    const double wall = factorizationMs(p, f.target, m);
                    row(name, label, toString(m), wall, cpuMs, f, f.seconds_total * 1e3);
                }
        }
        if (!o->json && !headNote.empty()) std::cout << headNote << "\n";
        if (o->json) {
            nlohmann::json j = {{"width", o->width}, {"height", o->height}, {"threads", workerCount()}, {"results", rows}};
            if (!headNote.empty()) j["skipped"] = headNote;
            printJson(j);
        }
        return kOk;
    });
}

}  // namespace hdrvr::cli
