// `hdrvr render` end to end: every operator and TF kind writes the documented files and report
// fields; bad input and unwritable output give the documented exit codes (cli.h).
#include "hdr/io/image_io.h"
#include "hdr/perception/jnd_error.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using hdrvr::ExrImage;
using hdrvr::PngImage;
using hdrvr::readExr;
using hdrvr::readPng;

const fs::path kTooth = fs::path(HDRVR_SHARED_DATA) / "vol_tooth/tooth_103x94x161_uint8.raw";

int run(const std::string& args) {
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr " + args + " > /dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json readJson(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    return nlohmann::json::parse(ss.str());
}

std::string toothSpec() { return kTooth.string() + ":103x94x161:uint8"; }

TEST(RenderCli, AutoStatesTheEditableCurvesErrorAndAPresetBringsItsShading) {
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path out = fs::temp_directory_path() / "hdrvr_render_cli_auto";
    // --tf auto keeps the exact equalization (tf.json) and states how far the viewer's editable
    // curve of at most 16 points is from it.
    ASSERT_EQ(run("render --raw " + toothSpec() + " --operator sum-value --tf auto --size 24x24 --step 1 --overwrite --out " +
                  out.string()), 0);
    const auto report = readJson(out / "report.json");
    const auto tf = readJson(out / "tf.json");
    const auto& eq = report.at("render").at("equalization");
    EXPECT_EQ(eq.at("points").get<size_t>(), tf.at("level").size());
    EXPECT_GT(eq.at("points").get<size_t>(), 16u);
    EXPECT_LE(eq.at("editable_points").get<int>(), 16);
    const double steps = report.at("render").at("jnd_steps").get<double>();
    EXPECT_GE(eq.at("editable_max_jnd").get<double>(), eq.at("editable_mean_jnd").get<double>());
    EXPECT_GE(eq.at("editable_mean_jnd").get<double>(), 0.0);
    EXPECT_LT(eq.at("editable_max_jnd").get<double>(), 0.02 * steps) << "within 2 % of the JND budget";
    // A preset's shading (ct-bone-dvr: 0.3 of the budget) applies unless --shading says otherwise.
    const std::string preset = "render --raw " + toothSpec() + " --tf ct-bone-dvr --size 16x16 --step 1 --overwrite --out " + out.string();
    ASSERT_EQ(run(preset), 0);
    EXPECT_NEAR(readJson(out / "report.json").at("render").at("shading_jnd").get<double>(), 0.3 * steps, 1e-9);
    ASSERT_EQ(run(preset + " --shading 0"), 0);
    EXPECT_EQ(readJson(out / "report.json").at("render").at("shading_jnd").get<double>(), 0.0);
    fs::remove_all(out);
}

TEST(RenderCli, EveryOperatorAndTfKindWritesTheDocumentedOutputs) {
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path base = fs::temp_directory_path() / "hdrvr_render_cli_test";
    fs::remove_all(base);
    struct Row { const char* op; const char* tf; } rows[] = {
        {"dvr", "ramp"}, {"dvr", "focus-context"}, {"sum-gradient", "auto"}, {"sum-product", "ramp"},
        {"max-value", "auto"}, {"max-product", "ramp"}, {"sum-value", "focus-context"}};
    int i = 0;
    for (const auto& r : rows) {
        // The renderer by its name and by its older CLI alias, alternately: report.json says the name.
        const std::string renderer = i % 2 ? "cpu" : "cpu-raycaster";
        const fs::path out = base / std::to_string(i++);
        ASSERT_EQ(run("render --raw " + toothSpec() + " --operator " + r.op + " --tf " + r.tf + " --renderer " + renderer +
                      " --profile lcd-medical-800 --size 24x20 --step 1 --out " + out.string()),
                  0)
            << r.op << " " << r.tf;
        for (const char* f : {"luminance.exr", "report.json", "tf.json", "tf_histogram.png", "preview_+0stops.png", "display.png"})
            EXPECT_TRUE(fs::exists(out / f)) << r.op << " " << r.tf << ": " << f;
        const auto rep = readJson(out / "report.json");
        const auto& ren = rep["render"];
        EXPECT_EQ(ren["operator"], r.op);
        EXPECT_EQ(ren["renderer"], "cpu-raycaster") << renderer;
        EXPECT_GT(ren["steps"].get<double>(), 0);
        EXPECT_GE(ren["seconds"].get<double>(), 0);
        EXPECT_EQ(ren["jnd_steps"], rep["jnd_steps"]);
        EXPECT_GT(ren["jnd_used"]["span_jnd"].get<double>(), 1.0) << r.op << " " << r.tf;
        EXPECT_LE(ren["jnd_used"]["span_jnd"].get<double>(), rep["jnd_steps"].get<double>() + 1);
        EXPECT_EQ(rep["nonfinite_pixels"], 0);
        const auto tf = readJson(out / "tf.json");
        EXPECT_EQ(tf["operator"], r.op);
        EXPECT_EQ(tf.contains("context"), std::string(r.tf) == "focus-context");
    }
    fs::remove_all(base);
}

TEST(RenderCli, PresetsAndCameraOptionsWork) {
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path out = fs::temp_directory_path() / "hdrvr_render_cli_preset";
    const std::string preset = (fs::path(HDRVR_SOURCE_RESOURCES) / "presets/ct-bone-colour-dvr.json").string();
    ASSERT_EQ(run("render --raw " + toothSpec() + " --tf " + preset + " --size 16x16 --step 1 --perspective --azimuth 40 "
                  "--elevation -20 --zoom 1.5 --shading 20 --out " + out.string()),
              0);
    const auto rep = readJson(out / "report.json");
    EXPECT_EQ(rep["render"]["tf"], "ct-bone-colour-dvr");
    EXPECT_EQ(rep["render"]["camera"]["projection"], "perspective");
    fs::remove_all(out);
}

TEST(RenderCli, BadInputAndOutputGiveTheDocumentedExitCodes) {
    EXPECT_EQ(run("render --raw /nonexistent.raw:2x2x2:uint8 --out /tmp/x"), 3);
    EXPECT_EQ(run("render --raw f.raw:2x2:uint8"), 3);
    EXPECT_EQ(run("render /nonexistent-folder"), 3);
    EXPECT_EQ(run("render --operator mip --raw f.raw:2x2x2:uint8"), 3);
    EXPECT_NE(run("render --size 10"), 0);
    EXPECT_EQ(run("render --bogus-option"), 2);
    EXPECT_EQ(run("render --renderer opengl --raw f.raw:2x2x2:uint8"), 2);  // not a renderer's name
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    EXPECT_EQ(run("render --raw " + toothSpec() + " --tf max-only.json --size 8x8"), 3);
    EXPECT_EQ(run("render --raw " + toothSpec() + " --operator max-value --tf focus-context --size 8x8"), 3);
    EXPECT_EQ(run("render --raw " + toothSpec() + " --size 8x8 --step 1 --out /proc/hdrvr-cannot-write"), 4);
}

// stdout and stderr of a run, and its exit code.
std::pair<int, std::string> runCaptured(const std::string& args) {
    const fs::path log = fs::temp_directory_path() / ("hdrvr_render_cli_log_" + std::to_string(getpid()));
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr " + args + " > " + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    fs::remove(log);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

// --scene: a saved scene renders exactly as the same choices given as options (the TF taken from the
// first render's tf.json, in JND); options beside --scene override the scene's; bad scenes are input errors.
TEST(RenderCli, ASceneRendersAsTheSameOptionsDoAndOptionsOverrideIt) {
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path dir = fs::temp_directory_path() / ("hdrvr_render_cli_scene_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    ASSERT_EQ(run("render --raw " + toothSpec() + " --operator max-value --profile lcd-medical-800 --size 24x20 --step 1 "
                  "--perspective --azimuth 30 --elevation -10 --zoom 1.2 --crop -20:20,-50:50,-90:90 --clip 0,1,0,-5 --out " +
                  (dir / "options").string()), 0);
    const auto tf = readJson(dir / "options" / "tf.json");
    nlohmann::json scene = {
        {"format", "hdrvr-scene"}, {"version", 1},
        {"study", {{"path", toothSpec()}}},
        {"operator", "max-value"},
        {"tf", {{"operand", "value"}, {"unit", "jnd"}, {"level", tf.at("level")}}},
        {"camera", {{"projection", "perspective"}, {"azimuth_deg", 30}, {"elevation_deg", -10}, {"zoom", 1.2}, {"width", 24}, {"height", 20}}},
        {"render", {{"step_voxels", 1}}},
        {"cuts", {{"crop_mm", {{"lo", {-20, -50, -90}}, {"hi", {20, 50, 90}}}}, {"clips", {{{"normal", {0, 1, 0}}, {"offset", -5}}}}}},
        {"display", {{"profile", "lcd-medical-800"}, {"jnd_steps", tf.at("jnd_steps")}}}};
    const fs::path file = dir / "tooth.hdrvr.json";
    std::ofstream(file) << scene.dump(2);
    ASSERT_EQ(run("render --scene " + file.string() + " --out " + (dir / "scene").string()), 0);
    const ExrImage a = readExr(dir / "options" / "luminance.exr"), b = readExr(dir / "scene" / "luminance.exr");
    ASSERT_EQ(a.luminance.data.size(), b.luminance.data.size());
    EXPECT_EQ(a.luminance.data, b.luminance.data) << "bit-identical";
    const auto report = readJson(dir / "scene" / "report.json");
    EXPECT_EQ(report.at("render").at("scene").at("file"), file.string());
    EXPECT_EQ(report.at("render").at("scene").at("overridden").size(), 0u);
    EXPECT_EQ(report.at("render").at("tf"), "scene");
    EXPECT_EQ(report.at("render").at("camera").at("projection"), "perspective");

    // Options beside --scene win: the size and the profile (the TF keeps its fraction of the budget).
    ASSERT_EQ(run("render --scene " + file.string() + " --size 12x10 --profile hdr-projector-2700 --out " + (dir / "over").string()), 0);
    const auto over = readJson(dir / "over" / "report.json");
    EXPECT_EQ(over.at("render").at("camera").at("width"), 12);
    EXPECT_EQ(over.at("render").at("jnd_steps"), readJson(dir / "over" / "tf.json").at("jnd_steps"));
    EXPECT_EQ(over.at("render").at("scene").at("overridden"), nlohmann::json::array({"--profile", "--size"}));
    const auto overTf = readJson(dir / "over" / "tf.json");
    const double ratio = overTf.at("jnd_steps").get<double>() / tf.at("jnd_steps").get<double>();
    EXPECT_NEAR(overTf.at("level").back()[1].get<double>(), tf.at("level").back()[1].get<double>() * ratio, 1e-9);

    // Refusals: an operator the scene's TF is not for, an unknown key, a study that is gone.
    const auto [opCode, opText] = runCaptured("render --scene " + file.string() + " --operator sum-gradient --out " + (dir / "x").string());
    EXPECT_EQ(opCode, 3);
    EXPECT_NE(opText.find("is for operator max-value"), std::string::npos) << opText;
    scene["camera"]["roll"] = 1;
    std::ofstream(dir / "bad.hdrvr.json") << scene.dump();
    const auto [keyCode, keyText] = runCaptured("render --scene " + (dir / "bad.hdrvr.json").string() + " --out " + (dir / "x").string());
    EXPECT_EQ(keyCode, 3);
    EXPECT_NE(keyText.find("unknown key 'camera.roll'"), std::string::npos) << keyText;
    EXPECT_FALSE(fs::exists(dir / "x"));
    fs::remove_all(dir);
}

// --cubic on the built-in phantom (512², the view where a short piece once turned a sum negative):
// within 0.5 JND p99 and 3 JND max of the 1/8-voxel march, and never below black.
TEST(RenderCli, TheCubicMarchGivesTheConvergedSum) {
    const fs::path dir = fs::temp_directory_path() / ("hdrvr_render_cli_cubic_" + std::to_string(getpid()));
    fs::remove_all(dir);
    const std::string common = "render --operator sum-gradient --size 512x512 --azimuth 270 --elevation 40 --out ";
    ASSERT_EQ(run(common + (dir / "cubic").string() + " --cubic"), 0);
    ASSERT_EQ(run(common + (dir / "fine").string() + " --step 0.125"), 0);
    const ExrImage a = readExr(dir / "cubic" / "luminance.exr"), b = readExr(dir / "fine" / "luminance.exr");
    const hdrvr::JndErrorStats e = hdrvr::compareInJnd(a.luminance, b.luminance);
    EXPECT_LT(e.p99, 0.5);
    EXPECT_LT(e.max, 3.0) << "at " << e.worst_x << "," << e.worst_y << ": " << e.worst_got_cd_m2 << " vs " << e.worst_expected_cd_m2;
    EXPECT_GE(*std::min_element(a.luminance.data.begin(), a.luminance.data.end()), 0.0f);
    fs::remove_all(dir);
}

// --cubic --cubic-max-step 0.125 (the viewer's full quality for max) on the built-in phantom: the
// 1/8-voxel split march's image (within 0.01 JND), recorded in the report; the exact maximum
// (--cubic alone) is not, where rays enter through a face at their maximum.
TEST(RenderCli, TheCubicMaxOverTheSplitMarchsSamplesIsThatMarchsImage) {
    const fs::path dir = fs::temp_directory_path() / ("hdrvr_render_cli_cubic_max_" + std::to_string(getpid()));
    fs::remove_all(dir);
    const std::string common = "render --operator max-value --size 256x256 --azimuth 30 --elevation 10 --out ";
    ASSERT_EQ(run(common + (dir / "samples").string() + " --cubic --cubic-max-step 0.125"), 0);
    ASSERT_EQ(run(common + (dir / "exact").string() + " --cubic"), 0);
    ASSERT_EQ(run(common + (dir / "split").string() + " --step 0.125"), 0);
    EXPECT_EQ(readJson(dir / "samples" / "report.json")["render"]["cubic_max_step_voxels"], 0.125);
    const ExrImage a = readExr(dir / "samples" / "luminance.exr"), x = readExr(dir / "exact" / "luminance.exr"),
                   b = readExr(dir / "split" / "luminance.exr");
    EXPECT_LT(hdrvr::compareInJnd(a.luminance, b.luminance).max, 0.01);
    EXPECT_GT(hdrvr::compareInJnd(x.luminance, b.luminance).max, 1.0);
    EXPECT_NE(run(common + (dir / "bad").string() + " --cubic --cubic-max-step -1"), 0);
    EXPECT_FALSE(fs::exists(dir / "bad" / "luminance.exr"));
    fs::remove_all(dir);
}

// A thick-slab preset (ct-thick-slab-mip) brings its slab, centred on the volume, unless --slab
// places one: the slab's maxima are those of a part of the volume — never above the whole MIP's, and
// below it where the brightest voxel of a ray lies outside the slab.
TEST(RenderCli, AThickSlabPresetBringsItsSlab) {
    const fs::path base = fs::temp_directory_path() / "hdrvr_render_cli_slab_preset";
    fs::remove_all(base);
    const std::string common = "render --size 32x32 --step 1 --profile lcd-medical-800 --out ";
    ASSERT_EQ(run(common + (base / "mip").string() + " --tf ct-mip"), 0);
    ASSERT_EQ(run(common + (base / "slab").string() + " --tf ct-thick-slab-mip"), 0);
    const auto cuts = readJson(base / "slab/report.json")["render"]["cuts"];
    ASSERT_TRUE(cuts.contains("slab")) << cuts.dump();
    EXPECT_EQ(cuts["slab"]["thickness_mm"], 20);
    EXPECT_TRUE(readJson(base / "mip/report.json")["render"]["cuts"].empty());
    const ExrImage mip = readExr(base / "mip/luminance.exr"), slab = readExr(base / "slab/luminance.exr");
    ASSERT_EQ(mip.luminance.data.size(), slab.luminance.data.size());
    int darker = 0;
    for (size_t i = 0; i < mip.luminance.data.size(); ++i) {
        EXPECT_LE(slab.luminance.data[i], mip.luminance.data[i] * (1 + 1e-6)) << i;
        darker += slab.luminance.data[i] < mip.luminance.data[i] * 0.99f;
    }
    EXPECT_GT(darker, 10) << "the slab hides the head's brightest voxels outside its 20 mm";
    ASSERT_EQ(run(common + (base / "own").string() + " --tf ct-thick-slab-mip --slab 0,0,0:5"), 0);
    EXPECT_EQ(readJson(base / "own/report.json")["render"]["cuts"]["slab"]["thickness_mm"], 5) << "--slab wins";
    fs::remove_all(base);
}

TEST(RenderCli, CropClipAndSlabCutTheVolumeAndAreRecorded) {
    // The tooth (103 × 94 × 161 voxels of 1 mm, x from 0 to 102 mm), seen along +y: 40 px columns of
    // 2R/40 = 5.33 mm about x = 51 mm. --crop keeps x >= 52.6 mm, between the rays of columns 19 and
    // 20: columns 0 … 19 are black on the display (the drive of a pixel no ray hits), columns 20 … 39
    // the uncropped render's, exactly.
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path base = fs::temp_directory_path() / "hdrvr_render_cli_cuts";
    fs::remove_all(base);
    const std::string common = "render --raw " + toothSpec() + " --operator max-value --profile lcd-medical-800 --size 40x40 --step 1 --out ";
    ASSERT_EQ(run(common + (base / "whole").string()), 0);
    ASSERT_EQ(run(common + (base / "crop").string() + " --crop 52.6:1000,-1000:1000,-1000:1000"), 0);
    const ExrImage whole = readExr(base / "whole/luminance.exr"), crop = readExr(base / "crop/luminance.exr");
    const PngImage drive = readPng(base / "crop/display.png");
    ASSERT_EQ(crop.luminance.width, 40);
    const float black = whole.luminance.data[0];  // the corner: no ray meets the volume
    const std::uint16_t blackDrive = drive.samples[0];
    int blackened = 0;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) {
            const size_t i = size_t(y) * 40 + x;
            if (x < 20) {
                EXPECT_EQ(crop.luminance.data[i], black) << x << "," << y;
                EXPECT_EQ(drive.samples[i * size_t(drive.channels)], blackDrive) << x << "," << y;
                blackened += whole.luminance.data[i] > black;
            } else {
                EXPECT_EQ(crop.luminance.data[i], whole.luminance.data[i]) << x << "," << y;
            }
        }
    EXPECT_GT(blackened, 200);
    const auto rep = readJson(base / "crop/report.json");
    EXPECT_EQ(rep["render"]["cuts"]["crop_mm"]["lo"][0], 52.6);
    EXPECT_EQ(rep["render"]["cuts"]["crop_mm"]["hi"][2], 1000);
    EXPECT_TRUE(readJson(base / "whole/report.json")["render"]["cuts"].empty());

    ASSERT_EQ(run(common + (base / "cuts").string() + " --clip 1,0,0,30 --clip 0,0,-2,-200 --slab 51,47,80:12.5"), 0);
    const auto cuts = readJson(base / "cuts/report.json")["render"]["cuts"];
    ASSERT_EQ(cuts["clip"].size(), 2u);
    EXPECT_EQ(cuts["clip"][1]["normal"][2], -2);
    EXPECT_EQ(cuts["clip"][1]["offset"], -200);
    EXPECT_EQ(cuts["slab"]["thickness_mm"], 12.5);
    EXPECT_EQ(cuts["slab"]["centre_mm"][1], 47);
    EXPECT_NEAR(cuts["slab"]["normal"][1].get<double>(), 1.0, 1e-12);  // the viewing direction, +y

    // Bad values: exit 3, the option, the value and what it takes named.
    struct Bad { std::string args, says; };
    std::string sevenClips;
    for (int i = 0; i < 7; ++i) sevenClips += " --clip 1,0,0," + std::to_string(i);
    for (const Bad& b : {Bad{" --crop 1:2,3:4", "--crop '1:2,3:4' is not X0:X1,Y0:Y1,Z0:Z1"},
                         Bad{" --crop 5:1,0:1,0:1", "the X range 5:1 mm is empty"},
                         Bad{" --crop 0:1,0:1,0:nan", "is not X0:X1,Y0:Y1,Z0:Z1"},
                         Bad{" --clip 0,0,0,5", "--clip '0,0,0,5': the normal NX,NY,NZ is zero"},
                         Bad{" --clip 1,0,x,5", "--clip '1,0,x,5' is not NX,NY,NZ,D"}, Bad{sevenClips, "--clip given 7 times"},
                         Bad{" --slab 1,2,3:0", "--slab '1,2,3:0': thickness 0 mm"},
                         Bad{" --slab 1,2,3", "--slab '1,2,3' is not X,Y,Z:THICKNESS"}}) {
        const auto [code, text] = runCaptured(common + (base / "bad").string() + b.args);
        EXPECT_EQ(code, 3) << b.args;
        EXPECT_NE(text.find(b.says), std::string::npos) << b.args << ": " << text;
        EXPECT_FALSE(fs::exists(base / "bad" / "report.json")) << b.args;
    }
    fs::remove_all(base);
}

// The importer's warnings reach stderr and report.json; the input's path is stored only when asked.
TEST(RenderCli, ImporterWarningsAreReportedAndThePathIsWithheld) {
    const fs::path ge = fs::path(HDRVR_SHARED_DATA) / "ct_head_ge_tilt_varspacing/dicom";
    if (!fs::exists(ge)) GTEST_SKIP() << "shared data not found at " << ge;
    const fs::path out = fs::temp_directory_path() / ("hdrvr_render_warnings_" + std::to_string(::getpid()));
    fs::remove_all(out);
    const fs::path errFile = out.string() + ".err";
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr render " + ge.string() + " --size 16x16 --step 2 --out " +
                            out.string() + " > /dev/null 2> " + errFile.string();
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream errIn(errFile);
    const std::string err{std::istreambuf_iterator<char>(errIn), {}};
    auto rep = readJson(out / "report.json");
    ASSERT_TRUE(rep["warnings"].is_array());
    EXPECT_GE(rep["warnings"].size(), 2u) << "gantry tilt and uneven spacing";
    for (const auto& w : rep["warnings"]) EXPECT_NE(err.find(w.get<std::string>()), std::string::npos) << "not on stderr: " << w;
    const std::string input = rep["input"];
    EXPECT_EQ(input.find(ge.string()), std::string::npos) << input;
    EXPECT_NE(input.find("withheld"), std::string::npos) << input;
    ASSERT_EQ(run("render " + ge.string() + " --size 16x16 --step 2 --show-phi --out " + out.string()), 0);
    rep = readJson(out / "report.json");
    EXPECT_NE(rep["input"].get<std::string>().find(ge.string()), std::string::npos);
    fs::remove_all(out);
    fs::remove(errFile);
}

TEST(RenderCli, RacingRendersIntoOneFolderLeaveOneCompleteSet) {
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path base = fs::temp_directory_path() / ("hdrvr_render_race_" + std::to_string(::getpid()));
    fs::remove_all(base);
    fs::create_directories(base);
    const fs::path out = base / "out";
    const char* ops[] = {"dvr", "max-value", "sum-value"};
    for (int round = 0; round < 3; ++round) {
        std::string script;
        for (int i = 0; i < 3; ++i)
            script += "(" + std::string(HDRVR_BIN_DIR) + "/hdrvr render --raw " + toothSpec() + " --operator " + ops[i] +
                      " --size 48x40 --step 1 --profile " + (i == 1 ? "hdr-led-8500" : "lcd-medical-800") + " --out " +
                      out.string() + " >/dev/null 2>&1; echo $? > " + (base / ("rc" + std::to_string(i))).string() + ") & ";
        ASSERT_EQ(std::system(("sh -c '" + script + "wait'").c_str()), 0);
        for (int i = 0; i < 3; ++i) {
            std::ifstream rc(base / ("rc" + std::to_string(i)));
            int code = -1;
            rc >> code;
            EXPECT_TRUE(code == 0 || code == 4) << "round " << round << " run " << i << " exit " << code;
        }
        // Exactly one complete set: the files report.json lists (and the marker), from one run.
        const auto rep = readJson(out / "report.json");
        std::set<std::string> listed{".hdrvr-result", "report.json"}, present;
        for (const auto& f : rep["files"]) listed.insert(f.get<std::string>());
        for (const auto& e : fs::directory_iterator(out)) present.insert(e.path().filename().string());
        EXPECT_EQ(present, listed) << "round " << round;
        EXPECT_EQ(readJson(out / "tf.json")["operator"], rep["render"]["operator"]) << "tf.json from another run";
        EXPECT_EQ(run("present " + (out / "luminance.exr").string() + " --profile lcd-desktop-300 --no-previews --out " +
                      (base / "check").string() + " --overwrite"),
                  0)
            << "luminance.exr is not a readable EXR";
        for (const auto& e : fs::directory_iterator(base)) {
            const std::string n = e.path().filename().string();
            EXPECT_EQ(n.find(".staging"), std::string::npos) << "left behind: " << n;
            EXPECT_EQ(n.find(".tmp"), std::string::npos) << "left behind: " << n;
        }
    }
    fs::remove_all(base);
}

TEST(RenderCli, AFolderWithOtherFilesIsRefusedAndLeftAlone) {
    if (!fs::exists(kTooth)) GTEST_SKIP() << "shared data not found at " << kTooth;
    const fs::path out = fs::temp_directory_path() / ("hdrvr_render_foreign_" + std::to_string(::getpid()));
    fs::remove_all(out);
    fs::create_directories(out);
    std::ofstream(out / "study-notes.txt") << "keep me";
    const std::string args = "render --raw " + toothSpec() + " --size 16x16 --step 1 --out " + out.string();
    EXPECT_EQ(run(args), 4);
    EXPECT_FALSE(fs::exists(out / "report.json"));
    EXPECT_EQ(run(args + " --overwrite"), 0);
    EXPECT_TRUE(fs::exists(out / "report.json"));
    std::ifstream notes(out / "study-notes.txt");
    std::string text;
    std::getline(notes, text);
    EXPECT_EQ(text, "keep me");
    fs::remove_all(out);
}

}  // namespace
