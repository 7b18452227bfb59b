// hdrvr bench present: how long the display processors take for a frame, per profile.
#include "app/cli.h"
#include "app/progress_line.h"
#include "hdr/dual_modulation.h"
#include "hdr/parallel.h"
#include "hdr/present.h"
#include "hdr/test_images.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <iomanip>
#include <iostream>

namespace hdrvr::cli {

void addBenchPresentCommand(CLI::App& bench, Registry& r) {
    struct Opts {
        int width = 1920, height = 1080, repeat = 7;
        bool json = false;
    };
    auto o = std::make_shared<Opts>();
    auto* sub = bench.add_subcommand("present", "Time dual-modulation factorization, PQ encoding and sdr drive for one frame");
    sub->add_option("--width", o->width)->capture_default_str()->check(CLI::Range(1, 16384));
    sub->add_option("--height", o->height)->capture_default_str()->check(CLI::Range(1, 16384));
    sub->add_option("--repeat", o->repeat, "Runs per figure (the median is reported)")->capture_default_str()->check(CLI::Range(1, 1000));
    sub->add_flag("--json", o->json);
    r.add(sub, [o]() -> int {
        const auto lib = profileLibrary();
        const Image img = syntheticTestImage("default", o->width, o->height);
        nlohmann::json rows = nlohmann::json::array();
        constexpr double kTargetMs = 50.0;  // issue: factorization of a 1920×1080 frame under 50 ms on 2 cores
        if (!o->json)
            std::cout << "frame " << o->width << "x" << o->height << ", median of " << o->repeat << " runs, " << workerCount()
                      << " threads\n"
                      << std::left << std::setw(22) << "profile" << std::setw(30) << "stage" << std::right << std::setw(10)
                      << "ms" << std::setw(16) << "vs 50 ms target" << std::setw(10) << "p99 JND" << "\n";
        // The progress line counts frames: each profile's runs, and the dual-modulation profiles'
        // warm-up and steady-state factorizations.
        const ProgressCallback progress = app::cliProgress();
        const std::array<const char*, 4> names{"hdr-projector-2700", "hdr-led-8500", "hdr10-pq-1000", "lcd-medical-800"};
        int frames = 0;
        for (const char* name : names)
            frames += o->repeat + (lib.load(name).kind() == DisplayKind::DualModulation ? 1 + o->repeat : 0);
        int done = 0;
        const auto frameDone = [&] {
            if (progress && !progress("bench present", ++done, frames, "frames")) throw Cancelled();
        };
        for (const char* name : names) {
            const auto p = lib.load(name);
            std::vector<double> core, fwd, total;
            DisplayFrame f;
            for (int i = 0; i < o->repeat; ++i) {
                f = presentFrame(img, p);
                fwd.push_back(f.seconds_forward * 1e3);
                total.push_back(f.seconds_total * 1e3);
                core.push_back(f.seconds_factorize * 1e3);
                frameDone();
            }
            if (p.kind() == DisplayKind::DualModulation) {
                // Steady state of a display loop: one backlight model and reused buffers, frame after
                // frame (the first frame also pays for the model and for fresh memory pages).
                core.clear();
                const BacklightModel model(p, img.width, img.height);
                Factorization fz;
                factorizeDualModulation(f.target, p, model, PresentOptions{}.dual_modulation_iterations, fz);  // warm-up
                frameDone();
                for (int i = 0; i < o->repeat; ++i) {
                    const auto t0 = std::chrono::steady_clock::now();
                    factorizeDualModulation(f.target, p, model, PresentOptions{}.dual_modulation_iterations, fz);
                    core.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                    frameDone();
                }
            }
            const auto median = [](std::vector<double> v) {
                std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
                return v[v.size() / 2];
            };
            const std::string stage = p.kind() == DisplayKind::DualModulation ? "factorization"
                                      : p.kind() == DisplayKind::Pq          ? "PQ encode + decode"
                                                                             : "sdr drive";
            const double ms = median(core);
            rows.push_back({{"profile", name}, {"stage", stage}, {"ms", ms}, {"forward_ms", median(fwd)},
                            {"total_ms_with_error_map", median(total)}, {"ratio_to_target", ms / kTargetMs},
                            {"jnd_error", {{"p99", f.jnd_error_stats.p99}, {"max", f.jnd_error_stats.max}}}});
            if (!o->json) {
                app::clearCliProgress();  // the row goes where the line was
                std::cout << std::left << std::setw(22) << name << std::setw(30) << stage << std::right << std::fixed
                          << std::setprecision(2) << std::setw(10) << ms << std::setw(15) << ms / kTargetMs << "x"
                          << std::setw(10) << f.jnd_error_stats.p99 << "\n"
                          << std::left << std::setw(22) << "" << std::setw(30) << "  total incl. forward + JND map"
                          << std::right << std::setw(10) << median(total) << "\n";
            }
        }
        if (o->json) printJson({{"width", o->width}, {"height", o->height}, {"threads", workerCount()}, {"results", rows}});
        return kOk;
    });
}

}  // namespace hdrvr::cli
