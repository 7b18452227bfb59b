// hdrvr bench pacs: retrieving a series from an archive, hdrvr's C-GET and C-MOVE against DCMTK's
// own getscu and movescu on the same series in the same run, and its WADO-RS retrieve against curl
// downloading the same multipart answer to one file (the floor for HTTP: no parsing, no files). The archive is a private Orthanc on
// loopback (dicom/net/private_archive.h) filled with the head phantom, so no site archive is touched
// and the figures measure the client and the archive, not a network.
#include "app/bench_util.h"
#include "app/cli.h"
#include "app/progress_line.h"
#include "core/error.h"
#include "dicom/head_phantom.h"
#include "dicom/net/dicomweb_client.h"
#include "dicom/net/dimse_client.h"
#include "dicom/net/private_archive.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <iostream>

namespace hdrvr::cli {

namespace {

namespace fs = std::filesystem;
namespace net = dicom::net;

struct FolderFigures {
    std::int64_t files = 0;
    std::uintmax_t bytes = 0;
};

FolderFigures countFiles(const fs::path& dir) {
    FolderFigures f;
    if (!fs::exists(dir)) return f;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) {
            ++f.files;
            f.bytes += e.file_size();
        }
    return f;
}

struct Method {
    std::string name;                                   // "C-GET", "C-MOVE", "WADO-RS"
    std::string peerName;                               // "getscu", "movescu", "curl"
    std::function<void(const fs::path&)> ours, peer;    // retrieve the series into an empty folder
    bool peerKeepsTheMultipart = false;                 // curl writes the answer as one file
    std::vector<double> oursS, peerS, oursCpu, peerCpu;
};

}  // namespace

void addBenchPacsCommand(CLI::App& bench, Registry& r) {
    auto* sub = bench.add_subcommand(
        "pacs",
        "Retrieve a series from a private Orthanc on loopback by C-GET, C-MOVE and WADO-RS, against getscu, movescu and curl (same run)");
    auto size = std::make_shared<int>(512);
    auto slices = std::make_shared<int>(1024);
    auto repeats = std::make_shared<int>(3);
    auto json = std::make_shared<bool>(false);
    auto work = std::make_shared<std::string>();
    sub->add_option("--size", *size, "Columns and rows of the phantom series")->check(CLI::Range(16, 1024));
    sub->add_option("--slices", *slices, "Slices (instances) of the phantom series")->check(CLI::Range(2, 1024));
    sub->add_option("--repeat", *repeats, "Timed retrieves of each (median reported), after one warm-up each")->check(CLI::Range(1, 20));
    sub->add_option("--work", *work, "Folder for the series, the archive and the retrieved copies (default: a new one under $TMPDIR, removed after)");
    sub->add_flag("--json", *json, "Print one JSON object");
    r.add(sub, [size, slices, repeats, json, work]() -> int {
        using Clock = std::chrono::steady_clock;
        const bool ownWork = work->empty();
        const fs::path dir = ownWork ? fs::temp_directory_path() / ("hdrvr-bench-pacs-" + std::to_string(::getpid())) : fs::path(*work);
        if (fs::exists(dir) && !fs::is_empty(dir)) throw UsageError("bench pacs: --work folder '" + dir.string() + "' is not empty");
        fs::create_directories(dir);
        struct Cleanup {
            fs::path dir;
            bool remove;
            ~Cleanup() {
                std::error_code ec;
                if (remove) fs::remove_all(dir, ec);
            }
        } cleanup{dir, ownWork};

        const ProgressCallback progress = app::cliProgress();
        dicom::HeadPhantomSpec spec;
        spec.columns = spec.rows = *size;
        spec.slices = *slices;
        spec.pixel_mm = 200.0 / spec.columns;
        spec.slice_mm = 160.0 / spec.slices;
        const fs::path series = dir / "series";
        dicom::writeHeadPhantom(series, spec, progress);
        const FolderFigures source = countFiles(series);

        // Our SCP (C-MOVE destination) and movescu's, on ports the archive's own must avoid.
        const int oursPort = net::freeLoopbackPort();
        const int peerPort = net::freeLoopbackPort({oursPort});
        net::PrivateArchiveOptions ao;
        ao.moveDestinations = {{"hdrvr", "HDRVR", oursPort}, {"movescu", "MOVESCU", peerPort}};
        ao.dicomWeb = true;
        net::PrivateArchive archive(dir / "archive", ao);
        const net::PacsNode node = archive.dimseNode();
        net::DimseSettings settings;
        settings.callingAeTitle = "HDRVR";
        settings.scpPort = oursPort;

        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(series))
            if (e.is_regular_file()) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        const auto t0 = Clock::now();
        const net::SendResult sent = net::sendFiles(node, settings, files, progress);
        const double storeS = std::chrono::duration<double>(Clock::now() - t0).count();
        if (sent.sent != static_cast<std::int64_t>(files.size()))
            throw Error("bench pacs: the archive stored " + std::to_string(sent.sent) + " of " + std::to_string(files.size()) + " instances");
        net::StudyQuery q;
        const net::FindResult found = net::findStudies(node, settings, q, true);
        if (found.studies.size() != 1 || found.studies.front().series.size() != 1)
            throw Error("bench pacs: the private archive should hold one study of one series");
        const std::string studyUid = found.studies.front().studyInstanceUid;
        const std::string seriesUid = found.studies.front().series.front().seriesInstanceUid;

        const std::string keys = " -S -k QueryRetrieveLevel=SERIES -k StudyInstanceUID=" + studyUid + " -k SeriesInstanceUID=" + seriesUid;
        const std::string where = " 127.0.0.1 " + std::to_string(node.port) + " > /dev/null 2>&1";
        const auto runPeer = [](const std::string& cmd, const char* tool) {
            if (std::system(cmd.c_str()) != 0) throw Error(std::string("bench pacs: ") + tool + " failed: " + cmd);
        };
        std::vector<Method> methods;
        methods.push_back({"C-GET", "getscu",
                           [&](const fs::path& out) { net::getStudy(node, settings, studyUid, seriesUid, out); },
                           [&](const fs::path& out) {
                               runPeer("getscu -aet HDRVR -aec " + node.aeTitle + keys + " -od " + shellQuote(out.string()) + where, "getscu");
                           },
                           false, {}, {}, {}, {}});
        methods.push_back({"C-MOVE", "movescu",
                           [&](const fs::path& out) { net::moveStudy(node, settings, studyUid, seriesUid, out); },
                           [&](const fs::path& out) {
                               runPeer("movescu -aet MOVESCU -aec " + node.aeTitle + " -aem MOVESCU +P " + std::to_string(peerPort) + keys +
                                           " -od " + shellQuote(out.string()) + where,
                                       "movescu");
                           },
                           false, {}, {}, {}, {}});
        net::PacsNode web;
        web.name = web.url = archive.dicomWebUrl();
        const std::string wadoUrl = web.url + "/studies/" + studyUid + "/series/" + seriesUid;
        methods.push_back({"WADO-RS", "curl",
                           [&](const fs::path& out) { net::dicomweb::retrieve(web, settings.timeouts, studyUid, seriesUid, out); },
                           [&](const fs::path& out) {
                               runPeer("curl -sf -H " + shellQuote("Accept: multipart/related; type=\"application/dicom\"; transfer-syntax=*") +
                                           " -o " + shellQuote((out / "series.multipart").string()) + " " + shellQuote(wadoUrl) +
                                           " > /dev/null 2>&1",
                                       "curl");
                           },
                           true, {}, {}, {}, {}});

        // Each retrieve goes into a new empty folder (a folder holding the series would be skipped as
        // complete); ours and the peer alternate which goes first, so neither always finds the
        // archive's cache warmer.
        const int total = static_cast<int>(methods.size()) * 2 * (*repeats + 1);
        int done = 0;
        const auto timed = [&](const std::function<void(const fs::path&)>& fn, const fs::path& out, int who, bool oneFile,
                               std::vector<double>* wall, std::vector<double>* cpu) {
            if (progress && !progress("bench pacs", done, total, "retrieves")) throw Cancelled();
            std::error_code ec;
            fs::remove_all(out, ec);
            fs::create_directories(out);
            const double c0 = cpuSeconds(who);
            const auto s0 = Clock::now();
            fn(out);
            const double s = std::chrono::duration<double>(Clock::now() - s0).count();
            const FolderFigures got = countFiles(out);
            if (oneFile ? got.bytes < source.bytes : got.files != source.files)
                throw Error("bench pacs: a retrieve into '" + out.string() + "' wrote " + std::to_string(got.files) + " of " +
                            std::to_string(source.files) + " instances");
            if (wall) wall->push_back(s);
            if (cpu) cpu->push_back(cpuSeconds(who) - c0);
            fs::remove_all(out, ec);
            ++done;
        };
        for (auto& m : methods)
            for (int i = 0; i <= *repeats; ++i) {
                const bool warm = i == 0;
                const auto one = [&](bool oursTurn) {
                    if (oursTurn) timed(m.ours, dir / "ours", RUSAGE_SELF, false, warm ? nullptr : &m.oursS, warm ? nullptr : &m.oursCpu);
                    else
                        timed(m.peer, dir / "peer", RUSAGE_CHILDREN, m.peerKeepsTheMultipart, warm ? nullptr : &m.peerS,
                              warm ? nullptr : &m.peerCpu);
                };
                one(i % 2 == 0);
                one(i % 2 != 0);
            }
        if (progress && !progress("bench pacs", total, total, "retrieves")) throw Cancelled();

        const double mib = static_cast<double>(source.bytes) / (1024.0 * 1024.0);
        const char* nodelayEnv = std::getenv("TCP_NODELAY");
        const std::string nodelay = nodelayEnv ? nodelayEnv : "unset";
        if (*json) {
            nlohmann::json j = {{"instances", source.files}, {"bytes", source.bytes}, {"columns", *size}, {"rows", *size},
                                {"repeats", *repeats}, {"store_seconds", storeS},
                                {"tcp_nodelay", nodelay}};
            for (const auto& m : methods) {
                const double a = median(m.oursS), b = median(m.peerS);
                j[m.name] = {{"hdrvr_seconds", a}, {"hdrvr_cpu_seconds", median(m.oursCpu)},
                             {m.peerName + "_seconds", b}, {m.peerName + "_cpu_seconds", median(m.peerCpu)},
                             {"ratio_" + m.peerName + "_over_hdrvr", b / a}, {"hdrvr_mib_per_s", mib / a}};
            }
            printJson(j);
            return kOk;
        }
        std::cout << "series   " << source.files << " instances of " << *size << "x" << *size << ", " << std::fixed << std::setprecision(0)
                  << mib << " MiB; private Orthanc on 127.0.0.1; medians of " << *repeats << " after a warm-up\n"
                  << "TCP_NODELAY=" << nodelay << " for every process (hdrvr sets it unless set; the archive and the peers inherit it)\n"
                  << "store    C-STORE of the series " << std::setprecision(2) << storeS << " s\n";
        for (const auto& m : methods) {
            const double a = median(m.oursS), b = median(m.peerS);
            std::cout << std::left << std::setw(8) << m.name << " hdrvr " << std::right << std::setprecision(2) << a << " s ("
                      << std::setprecision(0) << mib / a << " MiB/s, " << std::setprecision(2) << median(m.oursCpu) << " s CPU)  "
                      << m.peerName << " " << b << " s (" << median(m.peerCpu) << " s CPU)  ratio " << m.peerName
                      << "/hdrvr = " << b / a << (b >= a ? " (hdrvr no slower)\n" : " (hdrvr slower)\n");
        }
        return kOk;
    });
}

}  // namespace hdrvr::cli
