// Runs the real `hdrvr` executable: the CLI conventions (--json, exit codes, one-line errors).
#include "support/run_cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <regex>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using hdrvr::test::CliRun;

using hdrvr::test::runHdrvr;
using hdrvr::test::runHdrvrOnTerminal;

// One drawing of the progress line: "\rwrite  12/48 slices   25 %  0:01 elapsed, 0:03 left".
const std::regex kProgressLine(R"(\r[a-z ]+  \d+/\d+ [a-z]+ +\d+ %  \d+:\d\d elapsed, (\d+:\d\d|-:--) left)");

bool showsProgress(const std::string& terminal) { return std::regex_search(terminal, kProgressLine); }

// After the last drawing of the line, the terminal got the erase: back to column 0 over blanks.
bool progressEndsCleanly(const std::string& terminal) {
    const size_t last = terminal.rfind(" left");
    if (last == std::string::npos) return false;
    return std::regex_search(terminal.substr(last + 5), std::regex(R"(^ *\r +\r)"));
}

size_t filesIn(const fs::path& dir) {
    return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

fs::path tempDir(const std::string& name) { return hdrvr::test::freshTempDir("cli_" + name); }

}  // namespace

TEST(Cli, DisplayShowGivesThePapersJndCounts) {
    for (auto [name, jnds] : {std::pair{"hdr-projector-2700", 962}, std::pair{"hdr-led-8500", 1139}}) {
        const CliRun r = runHdrvr(std::string("display show ") + name + " --json");
        ASSERT_EQ(r.code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(std::floor(j["jnd_max"].get<double>()), jnds) << name;
        for (const char* k : {"name", "kind", "peak_cd_m2", "black_cd_m2", "ambient_cd_m2", "contrast", "jnd_min", "jnd_steps"})
            EXPECT_TRUE(j.contains(k)) << k;
    }
    const auto hdr10 = nlohmann::json::parse(runHdrvr("display show hdr10-pq-1000 --json").out);
    EXPECT_TRUE(hdr10["extrapolated"]["jnd_min"].get<bool>()) << "0.005 cd/m² black lies below the GSDF's range";
}

TEST(Cli, DisplayListFindsTheBuiltins) {
    const CliRun r = runHdrvr("display list --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GE(j["displays"].size(), 5u);
}

TEST(Cli, JndBothWays) {
    const auto a = nlohmann::json::parse(runHdrvr("jnd --luminance 100 --json").out);
    const double j = a["jnd"].get<double>();
    EXPECT_NEAR(j, 476.38, 0.01);
    const auto b = nlohmann::json::parse(runHdrvr("jnd --index " + std::to_string(j) + " --json").out);
    EXPECT_NEAR(b["luminance_cd_m2"].get<double>(), 100.0, 1e-3);
    EXPECT_TRUE(nlohmann::json::parse(runHdrvr("jnd -L 0 --json").out)["extrapolated"].get<bool>());
}

TEST(Cli, ErrorsAreOneLineWithDocumentedCodes) {
    const CliRun usage = runHdrvr("jnd --luminance");
    EXPECT_EQ(usage.code, 2);
    const CliRun neg = runHdrvr("jnd --luminance -5");
    EXPECT_EQ(neg.code, 3);
    EXPECT_NE(neg.err.find("--luminance"), std::string::npos) << neg.err;
    const CliRun unknown = runHdrvr("display show no-such-display");
    EXPECT_EQ(unknown.code, 3);
    EXPECT_NE(unknown.err.find("hdr-led-8500"), std::string::npos) << "lists the known names: " << unknown.err;
    EXPECT_EQ(std::count(unknown.err.begin(), unknown.err.end(), '\n'), 1) << unknown.err;

    const fs::path dir = tempDir("badprofile");
    std::ofstream(dir / "broken.json") << R"({"name":"broken","kind":"sdr","peak_cd_m2":0.5,"black_cd_m2":0.8,"panel":{"response":"gamma"}})";
    const CliRun bad = runHdrvr("display show " + (dir / "broken.json").string());
    EXPECT_EQ(bad.code, 3);
    EXPECT_NE(bad.err.find("black 0.8 cd/m² is not below peak 0.5"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("broken.json"), std::string::npos) << bad.err;
    fs::remove_all(dir);
}

TEST(Cli, PresentBuiltinWritesEverythingAndTonemapSeries) {
    const fs::path dir = tempDir("present");
    const CliRun r = runHdrvr("present --size 320x180 --out " + (dir / "out").string() + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto rep = nlohmann::json::parse(r.out);
    for (const auto& f : rep["files"]) EXPECT_TRUE(fs::exists(dir / "out" / f.get<std::string>())) << f;
    EXPECT_TRUE(fs::exists(dir / "out" / "input.exr"));
    EXPECT_GT(rep["jnd_error"]["max"].get<double>(), 1.0) << "the built-in image's sharp edges must show as error";

    const CliRun t = runHdrvr("tonemap " + (dir / "out" / "simulated.exr").string() + " -e 0 2 4 --out " + (dir / "tm.png").string());
    ASSERT_EQ(t.code, 0) << t.err;
    for (const char* s : {"tm_+0stops.png", "tm_+2stops.png", "tm_+4stops.png"}) EXPECT_TRUE(fs::exists(dir / s)) << s;

    const CliRun missing = runHdrvr("present " + (dir / "nope.exr").string() + " --out " + (dir / "o2").string());
    EXPECT_EQ(missing.code, 3);
    EXPECT_NE(missing.err.find("nope.exr"), std::string::npos);
    fs::remove_all(dir);
}

// Every command that writes a folder or a file writes it whole: a folder that holds the user's own
// files is refused (exit 4, naming the folder) and left as it was; a rerun replaces its own result
// whole; a failed write leaves no temporary file.
TEST(Cli, OutputFoldersAreWrittenWholeOrRefused) {
    const fs::path dir = tempDir("output_sets");
    const fs::path mine = dir / "mine";
    fs::create_directories(mine);
    std::ofstream(mine / "patient-notes.txt") << "keep";
    std::ofstream(dir / "ok.csv") << "0,0.5\n51,10\n102,50\n153,110\n204,200\n255,300\n";
    const std::string calibrate = "calibrate --measurements " + (dir / "ok.csv").string() + " --ambient 0 --out ";
    for (const std::string& args : {"phantom --size 16 --slices 2 --out " + mine.string(), calibrate + mine.string(),
                                    "present --size 32x18 --no-previews --out " + mine.string()}) {
        const CliRun r = runHdrvr(args);
        EXPECT_EQ(r.code, 4) << args << ": " << r.err;
        EXPECT_NE(r.err.find(mine.string()), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
    }
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"mine", "ok.csv"})) << "a staging folder was left behind";
    EXPECT_EQ(std::distance(fs::directory_iterator(mine), fs::directory_iterator()), 1);

    // A second phantom into the first one's folder replaces it: fewer slices, no stale CT0003.dcm.
    const fs::path ph = dir / "phantom";
    ASSERT_EQ(runHdrvr("phantom --size 16 --slices 4 --out " + ph.string()).code, 0);
    ASSERT_TRUE(fs::exists(ph / "CT0004.dcm"));
    ASSERT_EQ(runHdrvr("phantom --size 16 --slices 2 --out " + ph.string()).code, 0);
    EXPECT_TRUE(fs::exists(ph / "CT0002.dcm"));
    EXPECT_FALSE(fs::exists(ph / "CT0003.dcm"));
    // Calibrate twice into one folder: the default history keeps both sessions.
    const fs::path cal = dir / "cal";
    for (int i = 0; i < 2; ++i) ASSERT_EQ(runHdrvr(calibrate + cal.string()).code, 0);
    std::ifstream history(cal / "qa_history.jsonl");
    int sessions = 0;
    for (std::string line; std::getline(history, line);) sessions += !line.empty();
    EXPECT_EQ(sessions, 2);
    // import --out that cannot be written: exit 4, the file named, nothing left beside it.
    const CliRun imp = runHdrvr("import " + ph.string() + " --series 0 --out /proc/hdrvr-no-such/v.nrrd");
    EXPECT_EQ(imp.code, 4) << imp.err;
    EXPECT_NE(imp.err.find("/proc/hdrvr-no-such/v.nrrd"), std::string::npos) << imp.err;
    ASSERT_EQ(runHdrvr("import " + ph.string() + " --series 0 --out " + (dir / "v.nrrd").string()).code, 0);
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp") << "left behind: " << e.path();
    EXPECT_TRUE(fs::exists(dir / "v.nrrd"));
    fs::remove_all(dir);
}

// Unusual values are bad input (exit 3, one line naming the value and what is expected), never an
// internal error, a silent substitute or unbounded work.
TEST(Cli, UnusualValuesAreBadInputWithAClearMessage) {
    const fs::path dir = tempDir("unusual");
    struct Case {
        std::string args, mustName;
    };
    std::ofstream(dir / "huge.json") << R"({"name":"huge","kind":"sdr","peak_cd_m2":1e999,"black_cd_m2":0.1,"panel":{"response":"gamma"}})";
    std::ofstream(dir / "bright.json") << R"({"name":"bright","kind":"sdr","peak_cd_m2":1e300,"black_cd_m2":0.1,"panel":{"response":"gamma"}})";
    fs::create_directories(dir / "folder.json");
    fs::create_symlink(dir / "loop.json", dir / "loop.json");
    const std::string tooth = std::string(HDRVR_SHARED_DATA) + "/vol_tooth/tooth_103x94x161_uint8.raw:103x94x161:uint8";
    const Case cases[] = {
        {"present --size 4294967297x1 --out " + (dir / "o1").string(), "4294967297x1"},
        {"display show " + (dir / "huge.json").string(), "huge.json"},
        {"display show " + (dir / "folder.json").string(), "is a folder"},
        {"display show " + (dir / "loop.json").string(), "symbolic links"},
        {"display show /dev/zero", "larger than"},
        {"render --raw " + tooth + " --size 8x8 --shading nan --out " + (dir / "o2").string(), "--shading nan"},
        {"render --raw " + tooth + " --size 8x8 --step 1e-9 --out " + (dir / "o3").string(), "step 1e-09 voxels"},
        {"render --raw " + tooth + " --size 16384x16384 --step 0.0625 --out " + (dir / "o4").string(), "samples"},
        // A profile beyond the documented luminance range gave non-finite pixels with exit 0.
        {"render --profile " + (dir / "bright.json").string() + " --size 8x8 --out " + (dir / "o5").string(),
         "peak_cd_m2 1e+300 cd/m² is not within 1e-06 … 100000 cd/m²"},
        // A mistyped preset names the choices and the closest one.
        {"render --tf ct-bone-maxx --size 8x8 --out " + (dir / "o6").string(), "(did you mean 'ct-bone-max'?)"},
    };
    for (const auto& c : cases) {
        const CliRun r = runHdrvr(c.args);
        EXPECT_EQ(r.code, 3) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.mustName), std::string::npos) << c.args << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    // A mistyped command says what it is instead of "A subcommand is required".
    const CliRun typo = runHdrvr("rendr");
    EXPECT_EQ(typo.code, 2);
    EXPECT_NE(typo.err.find("'rendr' is not a command (did you mean 'render'?); commands: jnd, display"), std::string::npos) << typo.err;
    for (const char* v : {"o5", "o6"}) EXPECT_FALSE(fs::exists(dir / v)) << v;
    // tonemap --exposure nan used to write an all-black PNG with exit 0.
    ASSERT_EQ(runHdrvr("present --size 32x18 --no-previews --out " + (dir / "p").string()).code, 0);
    const CliRun nanExposure = runHdrvr("tonemap " + (dir / "p/input.exr").string() + " --exposure nan --out " + (dir / "t.png").string());
    EXPECT_EQ(nanExposure.code, 3) << nanExposure.err;
    EXPECT_NE(nanExposure.err.find("exposure nan"), std::string::npos) << nanExposure.err;
    EXPECT_FALSE(fs::exists(dir / "t.png"));
    fs::remove_all(dir);
}

// A command that loops over slices (the phantom writer, about a second at 512² × 32) shows one progress
// line on a terminal, redrawn in place and erased at the end; in a pipe it prints none.
TEST(Cli, ProgressOnATerminalEndsCleanlyAndNeverInAPipe) {
    const fs::path dir = tempDir("progress");
    const std::string args = "phantom --size 512 --slices 32 --out ";
    const CliRun tty = runHdrvrOnTerminal(args + (dir / "a").string());
    ASSERT_EQ(tty.code, 0) << tty.err;
    EXPECT_TRUE(showsProgress(tty.err)) << tty.err;
    EXPECT_NE(tty.err.find("write  "), std::string::npos) << "the stage is named: " << tty.err;
    EXPECT_NE(tty.err.find("/32 slices"), std::string::npos) << "done/total with the unit: " << tty.err;
    EXPECT_TRUE(progressEndsCleanly(tty.err)) << tty.err;
    EXPECT_EQ(tty.err.find('\n'), std::string::npos) << "one line, redrawn, never scrolled: " << tty.err;
    EXPECT_EQ(tty.out, "wrote 32 CT slices of 512x512 to " + (dir / "a").string() + "\n");

    const CliRun pipe = runHdrvr(args + (dir / "b").string());
    ASSERT_EQ(pipe.code, 0) << pipe.err;
    EXPECT_EQ(pipe.err, "") << "no progress in a pipe or a log";
    EXPECT_EQ(pipe.out, "wrote 32 CT slices of 512x512 to " + (dir / "b").string() + "\n");

    // --progress forces it on (also after the subcommand); --quiet turns off all but errors.
    const CliRun forced = runHdrvr(args + (dir / "c").string() + " --progress");
    ASSERT_EQ(forced.code, 0) << forced.err;
    EXPECT_TRUE(showsProgress(forced.err)) << forced.err;
    EXPECT_TRUE(progressEndsCleanly(forced.err)) << forced.err;
    const CliRun quiet = runHdrvrOnTerminal("--quiet " + args + (dir / "d").string());
    ASSERT_EQ(quiet.code, 0) << quiet.err;
    EXPECT_EQ(quiet.err, "");
    EXPECT_EQ(quiet.out, "");
    EXPECT_EQ(filesIn(dir / "d"), 33u) << "quiet, not idle: 32 slices and the result marker";
    const CliRun quietError = runHdrvrOnTerminal("--quiet import " + (dir / "nothing-here").string());
    EXPECT_EQ(quietError.code, 3);
    EXPECT_NE(quietError.err.find("hdrvr: "), std::string::npos) << "errors still show: " << quietError.err;

    // --json with stderr on a terminal: stdout is one JSON object and stderr stays empty.
    const CliRun json = runHdrvrOnTerminal("import " + (dir / "a").string() + " --series 0 --json");
    ASSERT_EQ(json.code, 0) << json.err;
    EXPECT_EQ(json.err, "");
    const auto parsed = nlohmann::json::parse(json.out);  // throws on anything but one JSON value
    EXPECT_TRUE(parsed.is_object());
    EXPECT_EQ(parsed["volume"]["dims"][2].get<int>(), 32);
    fs::remove_all(dir);
}

// Ctrl+C (SIGINT) mid-work cancels through the progress callback: the line is erased, one message,
// exit code 5, the work stops, and nothing of the cancelled set is left (no partial series, no
// staging folder), while an earlier result in the folder stays as it was.
TEST(Cli, InterruptCancelsCleanlyWithExitCode5) {
    const fs::path dir = tempDir("interrupt");
    for (const int sig : {SIGINT, SIGTERM}) {
        const fs::path out = dir / std::to_string(sig);
        ASSERT_EQ(runHdrvr("phantom --size 16 --slices 3 --out " + out.string()).code, 0);
        const CliRun r = runHdrvrOnTerminal("phantom --size 512 --slices 1024 --out " + out.string(), sig);
        EXPECT_EQ(r.code, 5) << "signal " << sig << ": " << r.err;
        const size_t msg = r.err.find("hdrvr: cancelled");
        ASSERT_NE(msg, std::string::npos) << r.err;
        EXPECT_TRUE(std::regex_search(r.err.substr(0, msg), std::regex(R"(\r +\r$)"))) << "the line is erased first: " << r.err;
        EXPECT_EQ(r.err.substr(msg), "hdrvr: cancelled\r\n");
        EXPECT_EQ(r.out, "");
        EXPECT_EQ(filesIn(out), 4u) << "the earlier 3-slice phantom and its marker, untouched";
        EXPECT_TRUE(fs::exists(out / "CT0003.dcm"));
        EXPECT_FALSE(fs::exists(out / "CT0004.dcm"));
    }
    EXPECT_EQ(filesIn(dir), 2u) << "a staging folder was left behind";
    fs::remove_all(dir);
}
