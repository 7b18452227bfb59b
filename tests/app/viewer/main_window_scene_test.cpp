// Saved scenes end to end: the viewer, on a DICOM head phantom opened from a folder, with a camera,
// an edited TF, a crop box, a clip plane, a display profile and a tone map of its own, saves a scene;
// `hdrvr render --scene` (the built binary, as the CLI tests run it) renders the same luminance image,
// bit for bit (the same CPU renderer on the same rays and tables); a fresh window that opens the scene
// loads the study and shows the same state and image. A scene whose study is gone is refused, naming
// the path and the UIDs. A sum with focus+context and a slab agrees the same way. Screenshots: build/artifacts/viewer_scene_opened.png.
#include "qt_test_env.h"

#include "app/viewer/main_window.h"
#include "app/viewer/render_view.h"
#include "dicom/head_phantom.h"
#include "hdr/io/image_io.h"
#include "hdr/perception/gsdf.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QSettings>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitForFullRender;
namespace fs = std::filesystem;

namespace {

int runCli(const std::string& args, const fs::path& log) {
    const std::string cmd = std::string(HDRVR_BIN_DIR) + "/hdrvr " + args + " > '" + log.string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readText(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The largest difference between two luminance images in JND (DICOM PS3.14 GSDF index), -1 when
// their sizes differ.
double maxJndDifference(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.data.size() != b.data.size()) return -1;
    double worst = 0;
    for (size_t i = 0; i < a.data.size(); ++i)
        worst = std::max(worst, std::abs(gsdfIndex({a.data[i]}).value - gsdfIndex({b.data[i]}).value));
    return worst;
}

size_t differingPixels(const Image& a, const Image& b) {
    size_t n = 0;
    for (size_t i = 0; i < std::min(a.data.size(), b.data.size()); ++i) n += a.data[i] != b.data[i];
    return n;
}

// A small head phantom written as DICOM into `dir` (64 × 64 × 24 voxels over the default field of view).
void writeSmallPhantom(const fs::path& dir) {
    dicom::HeadPhantomSpec spec;
    spec.columns = spec.rows = 64;
    spec.slices = 24;
    spec.pixel_mm = 200.0 / 64;
    spec.slice_mm = 160.0 / 24;
    dicom::writeHeadPhantom(dir, spec);
}

// The small phantom written into `folder` and opened in `w` from there (as the import dialog does).
void openSmallPhantom(MainWindow& w, const fs::path& folder) {
    writeSmallPhantom(folder);
    w.resize(1400, 900);
    w.show();
    w.openVolume(viewer_test::loadFirstVolume(folder));
}

}  // namespace

TEST(MainWindowScene, SavedSceneGivesTheViewersImageInTheCliAndOpensAgain) {
    QSettings().clear();
    const fs::path dir = viewer_test::tempDir().toStdString();
    MainWindow w;
    openSmallPhantom(w, dir / "study");
    ASSERT_TRUE(waitForFullRender(w));
    EXPECT_EQ(w.study().path, (dir / "study").string());
    EXPECT_FALSE(w.study().seriesUid.empty());
    EXPECT_FALSE(w.study().studyUid.empty());

    // Everything away from its default: size, display, TF, camera, crop box, clip plane, tone map.
    w.setRenderSize(80);
    w.setProfile("lcd-medical-800");
    TransferFunction tf = w.userTf();
    ASSERT_GE(tf.level.points.size(), 3u);
    tf.level.points[tf.level.points.size() / 2].y *= 0.7;
    w.setUserTf(tf);
    Camera c = w.renderView()->camera();
    c.azimuth_deg = 35;
    c.elevation_deg = 20;
    c.zoom = 1.4;
    w.renderView()->setCamera(c);
    auto* crop = w.findChild<QCheckBox*>("cropCheck");
    auto* xHi = w.findChild<QDoubleSpinBox*>("cropxHi");
    ASSERT_TRUE(crop && xHi);
    xHi->setValue(volumeCentre(*w.volume())[0] + 30);
    crop->setChecked(true);
    w.clipAtSlicePlane(SliceAxis::Coronal);
    w.setToneMap(ToneMap::JndRange);
    w.setExposure(1.5);
    ASSERT_TRUE(waitForFullRender(w));
    ASSERT_TRUE(w.cuts().crop);
    ASSERT_EQ(w.cuts().clips.size(), 1u);
    const Image viewer = w.lastOutput()->result.luminance;
    ASSERT_EQ(viewer.width, 80);

    const QString file = QString::fromStdString((dir / "head.hdrvr.json").string());
    ASSERT_TRUE(w.saveSceneTo(file)) << w.lastError().toStdString();
    const Scene saved = loadScene(file.toStdString());
    EXPECT_EQ(saved.profile, "lcd-medical-800");
    EXPECT_EQ(saved.tone_map, "jnd-range");
    EXPECT_EQ(saved.camera.width, 80);
    EXPECT_EQ(saved.tf, tf);
    const std::string text = readText(file.toStdString());
    for (const char* phi : {"PatientName", "patient_name", "PatientID", "BirthDate"})
        EXPECT_EQ(text.find(phi), std::string::npos) << phi;

    // The command line renders the scene: the same luminance, bit for bit (tolerance 0 JND).
    const fs::path out = dir / "cli";
    ASSERT_EQ(runCli("render --scene '" + file.toStdString() + "' --out '" + out.string() + "'", dir / "cli.log"), 0)
        << readText(dir / "cli.log");
    const ExrImage cli = readExr(out / "luminance.exr");
    EXPECT_EQ(maxJndDifference(viewer, cli.luminance), 0.0);
    EXPECT_EQ(differingPixels(viewer, cli.luminance), 0u) << "of " << viewer.data.size();
    const nlohmann::json report = nlohmann::json::parse(readText(out / "report.json"));
    EXPECT_EQ(report["render"]["scene"]["file"], file.toStdString());
    EXPECT_EQ(report["render"]["camera"]["azimuth_deg"], 35.0);
    EXPECT_EQ(report["render"]["cuts"]["clip"].size(), 1u);

    // An option beside --scene overrides the scene's value, and the report says which.
    ASSERT_EQ(runCli("render --scene '" + file.toStdString() + "' --size 40x30 --out '" + (dir / "cli40").string() + "'",
                     dir / "cli40.log"), 0)
        << readText(dir / "cli40.log");
    const ExrImage small = readExr(dir / "cli40" / "luminance.exr");
    EXPECT_EQ(small.luminance.width, 40);
    EXPECT_EQ(small.luminance.height, 30);
    const nlohmann::json report40 = nlohmann::json::parse(readText(dir / "cli40" / "report.json"));
    EXPECT_EQ(report40["render"]["scene"]["overridden"], nlohmann::json::array({"--size"}));

    // A fresh window opens the scene: the study loaded, every choice and the image restored.
    MainWindow w2;
    w2.resize(1400, 900);
    w2.show();
    ASSERT_TRUE(w2.openScene(file)) << w2.lastError().toStdString();
    ASSERT_TRUE(waitForFullRender(w2));
    EXPECT_EQ(w2.study(), w.study());
    EXPECT_EQ(sceneToJson(w2.currentScene()), sceneToJson(w.currentScene()));
    EXPECT_EQ(w2.cuts(), w.cuts());
    EXPECT_EQ(w2.renderSize(), 80);
    EXPECT_EQ(differingPixels(viewer, w2.lastOutput()->result.luminance), 0u);
    EXPECT_TRUE(w2.grab().save(viewer_test::artifactPath("viewer_scene_opened.png")));
}

// The other paths a render takes: a sum (its image-maximum normalization), focus+context with a focus
// range (remapped on the render worker in the viewer, in the command line before binding) and a
// thick slab.
TEST(MainWindowScene, ASumWithFocusContextAndASlabRendersTheSameInTheCli) {
    QSettings().clear();
    const fs::path dir = viewer_test::tempDir().toStdString();
    MainWindow w;
    openSmallPhantom(w, dir / "study");
    ASSERT_TRUE(waitForFullRender(w));
    w.setRenderSize(64);
    w.setOperator(Operator::SumValue);
    w.setFocusContext(true);
    w.setContextBudget(250);
    w.setFocusRange(ValueRange{200, 1500});  // the focus picked by value on the histogram
    auto* slab = w.findChild<QDoubleSpinBox*>("slabThickness");
    ASSERT_TRUE(slab);
    slab->setValue(40);
    Camera c = w.renderView()->camera();
    c.elevation_deg = -25;
    w.renderView()->setCamera(c);
    ASSERT_TRUE(waitForFullRender(w));
    ASSERT_TRUE(w.cuts().slab);
    ASSERT_TRUE(w.lastOutput()->tf.context) << "focus+context applied";
    const QString file = QString::fromStdString((dir / "sum.hdrvr.json").string());
    ASSERT_TRUE(w.saveSceneTo(file)) << w.lastError().toStdString();
    const Scene saved = loadScene(file.toStdString());
    EXPECT_EQ(saved.op, Operator::SumValue);
    EXPECT_EQ(saved.context_budget_jnd, 250.0);
    EXPECT_EQ(saved.focus_range, (ValueRange{200, 1500}));
    EXPECT_EQ(saved.bind.sum_normalization, SumNormalization::ImageMax);
    ASSERT_EQ(runCli("render --scene '" + file.toStdString() + "' --out '" + (dir / "cli").string() + "'", dir / "cli.log"), 0)
        << readText(dir / "cli.log");
    const ExrImage cli = readExr(dir / "cli" / "luminance.exr");
    const Image& viewer = w.lastOutput()->result.luminance;
    EXPECT_EQ(maxJndDifference(viewer, cli.luminance), 0.0);
    EXPECT_EQ(differingPixels(viewer, cli.luminance), 0u) << "of " << viewer.data.size();
}

TEST(MainWindowScene, SceneWhoseStudyIsGoneIsRefusedNamingPathAndUids) {
    QSettings().clear();
    const fs::path dir = viewer_test::tempDir().toStdString();
    Scene s;
    s.study = {(dir / "moved-away").string(), "1.2.826.0.1.3680043.99.1", "1.2.826.0.1.3680043.99.1", "1.2.826.0.1.3680043.99"};
    s.tf.level.points = {{0, 0}, {1000, 500}};
    s.camera.width = s.camera.height = 32;
    s.jnd_steps = 962;
    const fs::path file = dir / "gone.hdrvr.json";
    saveScene(s, file);
    MainWindow w;
    EXPECT_FALSE(w.openScene(QString::fromStdString(file.string())));
    const std::string e = w.lastError().toStdString();
    for (const std::string& part : {file.string(), s.study.path, s.study.seriesUid, s.study.studyUid, std::string("does not exist")})
        EXPECT_NE(e.find(part), std::string::npos) << "'" << part << "' not in: " << e;
    EXPECT_EQ(w.volume(), nullptr);

    // The command line: an input error (exit 3) with the same words.
    EXPECT_EQ(runCli("render --scene '" + file.string() + "' --out '" + (dir / "out").string() + "'", dir / "log"), 3);
    EXPECT_NE(readText(dir / "log").find("does not exist"), std::string::npos) << readText(dir / "log");
    EXPECT_FALSE(fs::exists(dir / "out"));
}
