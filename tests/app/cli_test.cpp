// Runs the real `hdrvr` executable: the CLI conventions (--json, exit codes, one-line errors).
#include "run_cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using hdrvr::test::CliRun;

using hdrvr::test::runHdrvr;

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
    };
    for (const auto& c : cases) {
        const CliRun r = runHdrvr(c.args);
        EXPECT_EQ(r.code, 3) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.mustName), std::string::npos) << c.args << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    // tonemap --exposure nan used to write an all-black PNG with exit 0.
    ASSERT_EQ(runHdrvr("present --size 32x18 --no-previews --out " + (dir / "p").string()).code, 0);
    const CliRun nanExposure = runHdrvr("tonemap " + (dir / "p/input.exr").string() + " --exposure nan --out " + (dir / "t.png").string());
    EXPECT_EQ(nanExposure.code, 3) << nanExposure.err;
    EXPECT_NE(nanExposure.err.find("exposure nan"), std::string::npos) << nanExposure.err;
    EXPECT_FALSE(fs::exists(dir / "t.png"));
    fs::remove_all(dir);
}
