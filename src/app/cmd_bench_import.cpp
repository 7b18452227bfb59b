// hdrvr bench import [PATH]: scan + load of a DICOM series against dcm2niix converting the same
// folder, in the same run. Without PATH: the largest series among the shared test data folders.
#include "app/cli.h"
#include "dicom/head_phantom.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "hdr/error.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <unistd.h>

namespace hdrvr::cli {

namespace {

namespace fs = std::filesystem;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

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
        const auto ours = [&] {
            const auto t0 = Clock::now();
            const auto scan = dicom::scanSeries(folder);
            if (scan.series.empty()) throw InputError("bench import: no series in '" + folder.string() + "'");
            const auto it = std::max_element(scan.series.begin(), scan.series.end(),
                                             [](const auto& a, const auto& b) { return a.slices < b.slices; });
            const auto loaded = dicom::loadSeries(*it);
            const double s = std::chrono::duration<double>(Clock::now() - t0).count();
            return std::make_pair(s, loaded.volume.dims);
        };
        const fs::path tmp = fs::temp_directory_path() / ("hdrvr-bench-dcm2niix-" + std::to_string(::getpid()));
        const std::string cmd = "dcm2niix -z n -b n -f %s -o " + shellQuote(tmp.string()) + " " + shellQuote(folder.string()) +
                                " > /dev/null 2>&1";
        const auto peer = [&] {
            fs::remove_all(tmp);
            fs::create_directories(tmp);
            const auto t0 = Clock::now();
            const int rc = std::system(cmd.c_str());
            const double s = std::chrono::duration<double>(Clock::now() - t0).count();
            return rc == 0 ? s : -1.0;
        };
        ours();
        const bool havePeer = peer() >= 0;
        std::vector<double> a, b;
        std::array<int, 3> dims{};
        for (int i = 0; i < *repeats; ++i) {
            const auto [s, d] = ours();
            a.push_back(s);
            dims = d;
            if (havePeer) b.push_back(peer());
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
        dicom::writeHeadPhantom(many, spec);
        std::vector<double> sc;
        for (int i = 0; i < *repeats + 1; ++i) {
            const auto t0 = Clock::now();
            const auto scan = dicom::scanSeries(many);
            const double t = std::chrono::duration<double>(Clock::now() - t0).count();
            if (i > 0) sc.push_back(t);  // the first run warms the page cache
            if (scan.series.size() != 1 || scan.series.front().slices != spec.slices)
                throw Error("bench import: scan of the " + std::to_string(spec.slices) + "-file folder found the wrong series");
        }
        fs::remove_all(many, ec);
        const double tscan = median(sc);
        if (*json) {
            nlohmann::json j = {{"folder", folder.string()}, {"dims", dims}, {"repeats", *repeats}, {"hdrvr_seconds", ta},
                                {"scan_files", *scanFiles}, {"scan_seconds", tscan}};
            if (havePeer) {
                j["dcm2niix_seconds"] = tb;
                j["ratio_dcm2niix_over_hdrvr"] = tb / ta;
            } else {
                j["dcm2niix_seconds"] = nullptr;
            }
            printJson(j);
            return kOk;
        }
        std::cout << "folder   " << folder.string() << "\nvolume   " << dims[0] << "x" << dims[1] << "x" << dims[2]
                  << "\nhdrvr    scan+load " << std::fixed << std::setprecision(3) << ta << " s (median of " << *repeats << ")\n";
        if (havePeer)
            std::cout << "dcm2niix convert   " << tb << " s (median of " << *repeats << ")\nratio    dcm2niix/hdrvr = "
                      << std::setprecision(2) << tb / ta << (tb > ta ? " (hdrvr faster)\n" : " (dcm2niix faster)\n");
        else
            std::cout << "dcm2niix not runnable (not on PATH?): no peer figure\n";
        std::cout << "scan     " << *scanFiles << " files (headers only) " << std::setprecision(3) << tscan << " s, "
                  << std::setprecision(0) << *scanFiles / tscan << " files/s\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
