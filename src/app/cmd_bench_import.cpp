// hdrvr bench import [PATH]: scan + load of a DICOM series against dcm2niix converting the same
// folder, in the same run. Without PATH: the largest series among the shared test data folders.
#include "app/bench_util.h"
#include "app/cli.h"
#include "app/progress_line.h"
#include "dicom/head_phantom.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sys/resource.h>
#include <unistd.h>

namespace hdrvr::cli {

namespace {

namespace fs = std::filesystem;

// The folder holding the most voxels among <shared data>/*/dicom and <shared data>/* folders.
fs::path largestSharedSeries() {
    const fs::path shared = fs::path(HDRVR_SOURCE_RESOURCES).parent_path().parent_path() / "shared" / "data";
    if (!fs::is_directory(shared)) throw InputError("bench import: no PATH given and shared data '" + shared.string() + "' not found");
    fs::path best;
    unsigned long long bestVoxels = 0;
    for (const auto& e : fs::directory_iterator(shared)) {
        if (!e.is_directory() || e.path().filename().string().rfind("ct_", 0) != 0) continue;
        const auto scan = dicom::scanSeries(e.path());
        for (const auto& s : scan.series) {
            const unsigned long long v = static_cast<unsigned long long>(s.dims[0]) * s.dims[1] * s.dims[2];
            if (v > bestVoxels && !s.frames.empty()) {
                bestVoxels = v;
                best = fs::path(s.frames.front().path).parent_path();
            }
        }
    }
    if (best.empty()) throw InputError("bench import: no DICOM series under '" + shared.string() + "'");
    return best;
}

}  // namespace

void addBenchImportCommand(CLI::App& bench, Registry& r) {
    auto* sub = bench.add_subcommand("import", "Scan + load a DICOM folder, against dcm2niix converting the same folder (same run)");
    auto path = std::make_shared<std::string>();
    auto repeats = std::make_shared<int>(3);
    auto json = std::make_shared<bool>(false);
    auto scanFiles = std::make_shared<int>(1000);
    sub->add_option("path", *path, "DICOM folder (default: the largest series in the shared test data)");
    sub->add_option("--repeat", *repeats, "Timed runs of each (median reported); one warm-up run each first")->check(CLI::Range(1, 50));
    sub->add_flag("--json", *json, "Print one JSON object");
    sub->add_option("--scan-files", *scanFiles, "Files in the generated folder whose listing (scan) is timed")->check(CLI::Range(2, 100000));
    r.add(sub, [path, repeats, json, scanFiles]() -> int {
        const fs::path folder = path->empty() ? largestSharedSeries() : fs::path(*path);
        using Clock = std::chrono::steady_clock;
        // The progress line counts runs: a warm-up and the timed runs of ours and of dcm2niix (counted
        // done at once when it is missing), writing the scan folder, and its scans.
        const ProgressCallback progress = app::cliProgress();
        const int total = 2 + 2 * *repeats + 1 + (*repeats + 1);
        int started = 0;
        const auto nextRun = [&] {
            if (progress && !progress("bench import", started, total, "runs")) throw Cancelled();
            return started++;
        };
        // Part [lo, hi) of run k, for the stages inside it.
        const auto runPart = [&](int k, double lo, double hi) {
            return progressPart(progress, ProgressReport::counted("bench import", k, total, "runs"), (k + lo) / total, (k + hi) / total);
        };
        std::vector<double> cpuA, cpuB;
        const auto ours = [&] {
            const int k = nextRun();
            const double c0 = cpuSeconds(RUSAGE_SELF);
            const auto t0 = Clock::now();
            const auto scan = dicom::scanSeries(folder, runPart(k, 0, 0.2));
            if (scan.series.empty()) throw InputError("bench import: no series in '" + folder.string() + "'");
            const auto it = std::max_element(scan.series.begin(), scan.series.end(),
                                             [](const auto& a, const auto& b) { return a.slices < b.slices; });
            dicom::LoadOptions lo;
            lo.progress = runPart(k, 0.2, 1);
            const auto loaded = dicom::loadSeries(*it, lo);
            const double s = std::chrono::duration<double>(Clock::now() - t0).count();
            cpuA.push_back(cpuSeconds(RUSAGE_SELF) - c0);
            return std::make_pair(s, loaded.volume.dims);
        };
        const fs::path tmp = fs::temp_directory_path() / ("hdrvr-bench-dcm2niix-" + std::to_string(::getpid()));
        const std::string cmd = "dcm2niix -z n -b n -f %s -o " + shellQuote(tmp.string()) + " " + shellQuote(folder.string()) +
                                " > /dev/null 2>&1";
        const auto peer = [&] {
            nextRun();
            fs::remove_all(tmp);
            fs::create_directories(tmp);
            const double c0 = cpuSeconds(RUSAGE_CHILDREN);
            const auto t0 = Clock::now();
            const int rc = std::system(cmd.c_str());
            const double s = std::chrono::duration<double>(Clock::now() - t0).count();
            cpuB.push_back(cpuSeconds(RUSAGE_CHILDREN) - c0);
            return rc == 0 ? s : -1.0;
        };
        ours();
        const bool havePeer = peer() >= 0;
        cpuA.clear();
        cpuB.clear();
        std::vector<double> a, b;
        std::array<int, 3> dims{};
        for (int i = 0; i < *repeats; ++i) {
            const auto [s, d] = ours();
            a.push_back(s);
            dims = d;
            if (havePeer) b.push_back(peer());
            else nextRun();
        }
        std::error_code ec;
        fs::remove_all(tmp, ec);
        const double ta = median(a), tb = havePeer ? median(b) : 0.0;
        // Listing speed: a folder of 1000 small CT slices (the phantom at 64×64×1000), headers only.
        const fs::path many = fs::temp_directory_path() / ("hdrvr-bench-scan-" + std::to_string(::getpid()));
        dicom::HeadPhantomSpec spec;
        spec.columns = spec.rows = 64;
        spec.slices = *scanFiles;
        spec.pixel_mm = 200.0 / 64;
        spec.slice_mm = 160.0 / spec.slices;
        dicom::writeHeadPhantom(many, spec, runPart(nextRun(), 0, 1));
        std::vector<double> sc;
        for (int i = 0; i < *repeats + 1; ++i) {
            const ProgressCallback scanProgress = runPart(nextRun(), 0, 1);
            const auto t0 = Clock::now();
            const auto scan = dicom::scanSeries(many, scanProgress);
            const double t = std::chrono::duration<double>(Clock::now() - t0).count();
            if (i > 0) sc.push_back(t);  // the first run warms the page cache
            if (scan.series.size() != 1 || scan.series.front().slices != spec.slices)
                throw Error("bench import: scan of the " + std::to_string(spec.slices) + "-file folder found the wrong series");
        }
        fs::remove_all(many, ec);
        if (progress && !progress("bench import", total, total, "runs")) throw Cancelled();
        const double tscan = median(sc);
        if (*json) {
            nlohmann::json j = {{"folder", folder.string()}, {"dims", dims}, {"repeats", *repeats}, {"hdrvr_seconds", ta},
                                {"scan_files", *scanFiles}, {"scan_seconds", tscan}};
            j["hdrvr_cpu_seconds"] = median(cpuA);
            if (havePeer) {
                j["dcm2niix_cpu_seconds"] = median(cpuB);
                j["dcm2niix_seconds"] = tb;
                j["ratio_dcm2niix_over_hdrvr"] = tb / ta;
            } else {
                j["dcm2niix_seconds"] = nullptr;
            }
            printJson(j);
            return kOk;
        }
        std::cout << "folder   " << folder.string() << "\nvolume   " << dims[0] << "x" << dims[1] << "x" << dims[2]
                  << "\nhdrvr    scan+load " << std::fixed << std::setprecision(3) << ta << " s wall, " << median(cpuA)
                  << " s CPU (medians of " << *repeats << ")\n";
        if (havePeer)
            std::cout << "dcm2niix convert   " << tb << " s wall, " << median(cpuB) << " s CPU (medians of " << *repeats
                      << ")\nratio    dcm2niix/hdrvr = " << std::setprecision(2) << tb / ta << " wall, " << median(cpuB) / median(cpuA)
                      << " CPU" << (tb > ta ? " (hdrvr faster)\n" : " (dcm2niix faster)\n");
        else
            std::cout << "dcm2niix not runnable (not on PATH?): no peer figure\n";
        std::cout << "scan     " << *scanFiles << " files (headers only) " << std::setprecision(3) << tscan << " s, "
                  << std::setprecision(0) << *scanFiles / tscan << " files/s\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
