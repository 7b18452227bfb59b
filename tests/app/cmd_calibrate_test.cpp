// `hdrvr calibrate` end to end, through the real executable: outputs, exit codes, QA history.
#include "hdr/io/image_io.h"
#include "hdr/perception/pq.h"
#include "support/run_cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using hdrvr::test::CliRun;
using hdrvr::test::runHdrvr;

fs::path tempDir(const std::string& name) { return hdrvr::test::freshTempDir("calibrate_" + name); }

nlohmann::json readJson(const fs::path& f) {
    std::ifstream in(f);
    return nlohmann::json::parse(in);
}

const std::string kMonitorLut = std::string(HDRVR_DCMTK_DATA) + "/monitor.lut";

}  // namespace

TEST(CalibrateCli, DcmtkMonitorFileGivesProfileReportPlotsAndHistory) {
    const fs::path dir = tempDir("monitor");
    const CliRun r = runHdrvr("calibrate --measurements " + kMonitorLut + " --class secondary --out " + dir.string() +
                        " --bits 10 --name dcmtk-monitor --serial 'SN 42' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["ambient_cd_m2"], 1.0);  // from the file's `amb` line
    EXPECT_EQ(j["input_bits"], 10);
    for (const char* f : {"profile.json", "report.json", "response.png", "deviation.png", "session.json", "qa_history.jsonl"})
        EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
    const auto report = readJson(dir / "report.json");
    for (const char* k : {"pass", "max_deviation_percent", "luminance_ratio", "jnd_steps"}) EXPECT_TRUE(report.contains(k)) << k;
    EXPECT_EQ(report["pass"], false);  // DCMTK's sample monitor: ambient 1 cd/m² on a 0.19 cd/m² black
    EXPECT_EQ(report["jnd_steps"], 418);
    EXPECT_TRUE(report["calibrated_prediction"]["contrast_response_pass"].get<bool>());
    const auto profile = readJson(dir / "profile.json");
    EXPECT_EQ(profile["calibration"]["lut"].size(), 1024u);
    EXPECT_EQ(profile["panel"]["response"], "table");
    // The written profile is a valid profile for the rest of hdrvr.
    const CliRun show = runHdrvr("display show " + (dir / "profile.json").string() + " --json");
    ASSERT_EQ(show.code, 0) << show.err;
    EXPECT_EQ(nlohmann::json::parse(show.out)["jnd_steps"], 418);
    // … and `present` drives it through its measured panel table (the forward model of its error report).
    const CliRun present = runHdrvr("present -p " + (dir / "profile.json").string() + " -o " + (dir / "present").string() +
                                    " --size 160x90 --no-previews --json");
    ASSERT_EQ(present.code, 0) << present.err;
    EXPECT_EQ(nlohmann::json::parse(present.out)["jnd_steps"], 418);
    // PNG signature.
    std::ifstream png(dir / "response.png", std::ios::binary);
    std::array<char, 8> sig{};
    png.read(sig.data(), 8);
    EXPECT_EQ(std::string(sig.data() + 1, 3), "PNG");
    // A second session appends to the given history.
    const fs::path history = dir / "site" / "history.jsonl";
    for (int i = 0; i < 2; ++i)
        ASSERT_EQ(runHdrvr("calibrate --measurements " + kMonitorLut + " --ambient 0.05 --out " + dir.string() +
                        " --history " + history.string()).code, 0);
    std::ifstream in(history);
    int lines = 0;
    for (std::string line; std::getline(in, line); ++lines) {
        const auto rec = nlohmann::json::parse(line);
        EXPECT_EQ(rec["ambient_cd_m2"], 0.05);
        EXPECT_EQ(rec["readings"].size(), 256u);
        EXPECT_TRUE(rec["serial"].is_null());
    }
    EXPECT_EQ(lines, 2);
    EXPECT_EQ(readJson(dir / "session.json")["display"], "monitor");
}

TEST(CalibrateCli, SyntheticPanelsPassAndFail) {
    const fs::path dir = tempDir("synthetic");
    // Gamma 2.2, 0.5 … 300 cd/m², at the 18 TG18-LN levels.
    {
        std::ofstream f(dir / "gamma.csv");
        f << "ddl,cd_m2\n";
        for (int k = 0; k < 18; ++k) {
            const int d = int(std::lround(k * 255.0 / 17));
            f << d << "," << 0.5 + 299.5 * std::pow(d / 255.0, 2.2) << "\n";
        }
    }
    const CliRun g = runHdrvr("calibrate --measurements " + (dir / "gamma.csv").string() + " --ambient 0.1 --class primary --out " +
                        (dir / "g").string() + " --json");
    ASSERT_EQ(g.code, 0) << g.err;
    const auto jg = nlohmann::json::parse(g.out);
    EXPECT_EQ(jg["pass"], false);
    EXPECT_GT(jg["max_deviation_percent"].get<double>(), 45.0);
    EXPECT_LT(jg["predicted_max_deviation_percent"].get<double>(), 10.0);
    // Its own calibrated response, measured again (here: the predicted levels), passes.
    const auto rep = readJson(dir / "g" / "report.json")["calibrated_prediction"];
    {
        std::ofstream f(dir / "calibrated.csv");
        for (size_t i = 0; i < rep["steps"].size(); ++i) {
            const auto& s = rep["steps"][i];
            if (i == 0) f << s["level_low"].get<double>() << "," << s["cd_m2_low"].get<double>() - 0.1 << "\n";
            f << s["level_high"].get<double>() << "," << s["cd_m2_high"].get<double>() - 0.1 << "\n";
        }
    }
    const CliRun c = runHdrvr("calibrate --measurements " + (dir / "calibrated.csv").string() + " --ambient 0.1 --out " +
                        (dir / "c").string() + " --json");
    ASSERT_EQ(c.code, 0) << c.err;
    EXPECT_EQ(nlohmann::json::parse(c.out)["pass"], true);
}

TEST(CalibrateCli, ErrorsHaveDocumentedCodes) {
    const fs::path dir = tempDir("errors");
    std::ofstream(dir / "bad.csv") << "0,0.5\n128,nan\n255,300\n";
    const CliRun bad = runHdrvr("calibrate --measurements " + (dir / "bad.csv").string() + " --ambient 0 --out " + (dir / "o").string());
    EXPECT_EQ(bad.code, 3);
    EXPECT_NE(bad.err.find("line 2: luminance nan is NaN"), std::string::npos) << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1);
    std::ofstream(dir / "ok.csv") << "0,0.5\n51,10\n102,50\n153,110\n204,200\n255,300\n";
    const CliRun noAmbient = runHdrvr("calibrate --measurements " + (dir / "ok.csv").string() + " --out " + (dir / "o").string());
    EXPECT_EQ(noAmbient.code, 2);
    EXPECT_NE(noAmbient.err.find("--ambient"), std::string::npos);
    const CliRun badClass = runHdrvr("calibrate --measurements " + (dir / "ok.csv").string() + " --ambient 0 --class tertiary --out x");
    EXPECT_EQ(badClass.code, 2);
    const CliRun cannotWrite = runHdrvr("calibrate --measurements " + (dir / "ok.csv").string() + " --ambient 0 --out /proc/hdrvr");
    EXPECT_EQ(cannotWrite.code, 4) << cannotWrite.err;
}

// An HDR10 monitor 10 % too bright, clipping at 1000 cd/m²: tracking fails, the correction brings it
// within the tolerance; the profile is a PQ profile with the correction LUT.
TEST(CalibrateCli, PqMonitorTrackingAndCorrection) {
    const fs::path dir = tempDir("pq");
    {
        std::ofstream f(dir / "hdr10.csv");
        f << "code,cd_m2\n";
        for (int c = 0; c <= 1023; c += (c == 1008 ? 15 : 16)) {
            const double t = hdrvr::pqDecode(hdrvr::pqSignalFromCode(c, 10, false)).cd_m2;
            f << c << "," << std::clamp(1.1 * t, 0.005, 1000.0) << "\n";
        }
    }
    const CliRun r = runHdrvr("calibrate --pq --measurements " + (dir / "hdr10.csv").string() + " --ambient 0.05 --out " +
                           (dir / "o").string() + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["pass"], false);
    EXPECT_GT(j["max_error_jnd"].get<double>(), 2.0);
    EXPECT_LT(j["corrected_max_error_jnd"].get<double>(), 2.0);
    EXPECT_GT(j["clipped"].get<int>(), 10);
    EXPECT_TRUE(fs::is_regular_file(dir / "o" / "pq_tracking.png"));
    const auto report = readJson(dir / "o" / "report.json");
    EXPECT_NEAR(report["luminance_ratio"].get<double>(), 1000.05 / 0.055, 1.0);
    EXPECT_GT(report["jnd_steps"].get<int>(), 700);
    EXPECT_LT(report["corrected_prediction"]["max_error_jnd"].get<double>(), 2.0);
    const auto profile = readJson(dir / "o" / "profile.json");
    EXPECT_EQ(profile["kind"], "pq");
    EXPECT_EQ(profile["calibration"]["function"], "pq");
    EXPECT_EQ(profile["calibration"]["lut"].size(), 1024u);
    EXPECT_EQ(runHdrvr("display show " + (dir / "o" / "profile.json").string() + " --json").code, 0);
}

// Dual modulation: the PSF from an EXR capture of one LED, the panel from readings at full backlight.
TEST(CalibrateCli, DualModulationPsfFromExr) {
    const fs::path dir = tempDir("dual");
    hdrvr::Image led(200, 160, 1);
    for (int y = 0; y < 160; ++y)
        for (int x = 0; x < 200; ++x) {
            const double r = std::hypot(x - 101.5, y - 79.0) / 18.0;  // 18 px between LEDs
            led.at(x, y) = float(1.5 + 3000.0 * std::exp(-0.5 * r * r / (1.2 * 1.2)));
        }
    hdrvr::writeExr(dir / "led.exr", led);
    {
        std::ofstream f(dir / "panel.csv");
        for (int k = 0; k < 18; ++k) {
            const int d = int(std::lround(k * 255.0 / 17));
            f << d << "," << 0.01 + 8000.0 * std::pow(d / 255.0, 2.2) << "\n";
        }
    }
    const CliRun r = runHdrvr("calibrate --dual-modulation hdr-led-8500 --psf-capture " + (dir / "led.exr").string() +
                           " --led-spacing 18 --measurements " + (dir / "panel.csv").string() + " --ambient 0.01 --out " +
                           (dir / "o").string() + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NEAR(nlohmann::json::parse(r.out)["psf_sigma"].get<double>(), 1.2, 0.012);
    const auto profile = readJson(dir / "o" / "profile.json");
    EXPECT_EQ(profile["kind"], "dual-modulation");
    EXPECT_NEAR(profile["backlight"]["psf"]["radial"][4].get<double>(), std::exp(-0.5 / (1.2 * 1.2)), 0.02);  // r = 1
    EXPECT_EQ(profile["panel"]["response"], "table");
    EXPECT_EQ(runHdrvr("display show " + (dir / "o" / "profile.json").string() + " --json").code, 0);
    EXPECT_EQ(runHdrvr("calibrate --dual-modulation hdr-led-8500 --measurements " + (dir / "panel.csv").string() +
                    " --ambient 0 --out " + (dir / "p").string()).code, 2);
}
