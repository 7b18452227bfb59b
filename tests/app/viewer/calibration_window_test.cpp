// Drives the calibration session window (Tools → Calibrate display…) as a user does: readings typed
// into the table or on the pattern window, imported from files, the chart and pass/fail as they come
// in, the full-screen TG18-LN pattern grabbed and checked pixel by pixel, save → the profile loads
// back through the profile library, the session record in the QA history, and the main window's
// menu and profile list. A screenshot of the session window goes to build/artifacts/.
#include "qt_test_env.h"

#include "app/viewer/calibration_window.h"
#include "app/viewer/main_window.h"
#include "app/viewer/pattern_window.h"

#include "hdr/calibration/calibration.h"
#include "hdr/io/calibration_json.h"
#include "hdr/perception/gsdf.h"
#include "hdr/display/measurements.h"
#include "hdr/io/profile_json.h"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QFile>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QTimer>
#include <QMenuBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTest>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

using namespace hdrvr;
using namespace hdrvr::viewer;
using viewer_test::waitFor;

namespace {
namespace fs = std::filesystem;

// A display whose emitted luminance follows the GSDF exactly between black and peak at the eye
// (ambient included): what a perfectly calibrated display reads.
std::function<double(double)> gsdfDisplay(double black, double peak, double amb, int maxDdl) {
    const double j0 = gsdfIndex({black + amb}).value, j1 = gsdfIndex({peak + amb}).value;
    return [=](double d) { return gsdfLuminance({j0 + d / maxDdl * (j1 - j0)}).cd_m2 - amb; };
}
// The classic uncalibrated desktop panel: gamma 2.2 between 0.5 and 300 cd/m².
double gamma22(double d) { return 0.5 + 299.5 * std::pow(d / 255, 2.2); }

QString typed(double cd_m2) { return QString::number(cd_m2, 'g', 10); }

class CalibrationWindowTest : public ::testing::Test {
protected:
    void SetUp() override {
        profiles = fs::path(viewer_test::tempDir().toStdString());
        history = viewer_test::tempDir();
        qputenv("HDRVR_CALIBRATION_HISTORY", history.toLocal8Bit());
        w = std::make_unique<CalibrationWindow>(std::vector<fs::path>{profiles});
        w->resize(1500, 860);
        w->show();
    }
    void TearDown() override {
        if (w) w->close();
        w.reset();
        qunsetenv("HDRVR_CALIBRATION_HISTORY");
    }
    // Types the reading of `L` at each pattern level, always into the row the window moved on to.
    void typeAll(const std::function<double(double)>& L) {
        for (size_t k = 0; k < w->patternDdls().size(); ++k) {
            const int row = w->currentRow();
            w->enterReading(row, typed(L(w->patternDdls()[size_t(row)])));
        }
    }
    fs::path profiles;
    QString history;
    std::unique_ptr<CalibrationWindow> w;
};

TEST_F(CalibrationWindowTest, PerfectGsdfDisplayPassesAsReadingsComeIn) {
    w->setDisplayName("reading-room-1");
    w->setAmbient(0.2);
    const auto L = gsdfDisplay(0.6, 450, 0.2, 255);
    ASSERT_EQ(w->patternDdls().size(), 18u);
    EXPECT_EQ(w->readingsTable()->rowCount(), 18);
    EXPECT_FALSE(w->conformance());
    EXPECT_TRUE(w->neededText().contains("needs 2 more reading(s)")) << w->neededText().toStdString();
    EXPECT_TRUE(w->responseChart().isNull());
    // The first reading is black: the pattern moves on to the next level, the chart still waits.
    w->enterReading(0, typed(L(0)));
    EXPECT_EQ(w->currentRow(), 1);
    EXPECT_FALSE(w->conformance());
    EXPECT_TRUE(w->neededText().contains("needs 1 more reading(s)")) << w->neededText().toStdString();
    w->enterReading(1, typed(L(15)));
    ASSERT_TRUE(w->conformance());
    EXPECT_EQ(w->conformance()->steps.size(), 1u);
    EXPECT_TRUE(w->summaryText().contains("Preliminary")) << w->summaryText().toStdString();
    EXPECT_FALSE(w->responseChart().isNull());
    typeAll(L);
    const auto r = w->conformance();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->steps.size(), 17u);
    // ~0 %: the only error is the 10 significant digits the readings were typed with.
    EXPECT_LT(r->maxDeviationPercent, 1e-4);
    EXPECT_TRUE(r->pass);
    EXPECT_TRUE(w->summaryText().contains("<b>PASS</b> (primary, ±10 %)")) << w->summaryText().toStdString();
    EXPECT_FALSE(w->summaryText().contains("Preliminary"));
    EXPECT_TRUE(w->summaryText().contains(QString("L'max/L'min %1 (required ≥ 250: ok)").arg(r->luminanceRatio, 0, 'f', 0)))
        << w->summaryText().toStdString();
    EXPECT_TRUE(w->summaryText().contains("= 0.33 × L_min (TG270 ≤ 0.67: ok")) << w->summaryText().toStdString();
    EXPECT_TRUE(w->neededText().contains("All 18 levels measured")) << w->neededText().toStdString();
    EXPECT_EQ(w->readingsTable()->item(17, 3)->text(), "ok");
    EXPECT_EQ(w->responseChart().size(), QSize(560, 300));
    EXPECT_EQ(w->deviationChart().size(), QSize(560, 300));
    w->setSerial("SN 0815");
    EXPECT_TRUE(w->grab().save(viewer_test::artifactPath("calibration_session_window.png")));
}

// The library's stated margin (tests/hdr/calibration/calibration_test.cpp, Gamma22PanelFailsPrimary): the worst
// step, DDL 15→30, is 45–55 % off and 14 of the 17 steps fail primary.
TEST_F(CalibrationWindowTest, Gamma22PanelFailsPrimaryByTheLibrarysMargin) {
    w->setDisplayName("desk-7");
    w->setAmbient(0.1);
    typeAll(gamma22);
    const auto r = w->conformance();
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->pass);
    EXPECT_GT(r->maxDeviationPercent, 45.0);
    EXPECT_LT(r->maxDeviationPercent, 55.0);
    EXPECT_EQ(r->failingSteps, 14);
    EXPECT_TRUE(w->summaryText().contains("<b>FAIL</b> (primary, ±10 %)")) << w->summaryText().toStdString();
    EXPECT_TRUE(w->summaryText().contains("14/17 steps outside")) << w->summaryText().toStdString();
    // The step column shows the worst step at DDL 30 (15→30) with its mark.
    const QString worst = w->readingsTable()->item(2, 2)->text();
    EXPECT_TRUE(worst.startsWith("+") && worst.endsWith("✗")) << worst.toStdString();
    EXPECT_NEAR(worst.mid(1, worst.indexOf(' ') - 1).toDouble(), r->maxDeviationPercent, 0.05);
    // Secondary (±20 %) is judged on the same readings when the class changes.
    w->setDisplayClass(DisplayClass::Secondary);
    ASSERT_TRUE(w->conformance());
    EXPECT_EQ(w->conformance()->tolerancePercent, 20);
    EXPECT_TRUE(w->summaryText().contains("(secondary, ±20 %)"));
}

TEST_F(CalibrationWindowTest, BadReadingsAreFlaggedAndNamed) {
    w->setDisplayName("room-4");
    w->setAmbient(0.1);
    w->enterReading(0, "0.5");
    w->enterReading(1, "2.1");
    w->enterReading(2, "5.5");
    EXPECT_EQ(w->currentRow(), 3);
    w->enterReading(3, "4.9");  // less than DDL 30's reading: not monotone
    EXPECT_EQ(w->currentRow(), 3) << "a flagged reading must not move the pattern on";
    const QString p = w->rowProblem(3);
    EXPECT_TRUE(p.contains("reading 4.9 cd/m² at DDL 45 does not exceed 5.5 cd/m² at DDL 30")) << p.toStdString();
    EXPECT_TRUE(w->readingsTable()->item(3, 3)->text().startsWith("✗"));
    EXPECT_EQ(w->readingsTable()->item(3, 1)->background().color(), QColor(255, 205, 200));
    EXPECT_TRUE(w->rowProblem(2).isEmpty());
    EXPECT_FALSE(w->conformance()) << "no chart from non-monotone readings";
    EXPECT_TRUE(w->summaryText().contains("do not increase"));
    EXPECT_TRUE(w->neededText().contains("1 flagged reading(s)")) << w->neededText().toStdString();
    // Not a number, negative: marked and explained, nothing crashes.
    w->enterReading(4, "abc");
    EXPECT_TRUE(w->rowProblem(4).contains("'abc' at DDL 60 is not a number; expected a luminance in cd/m²"))
        << w->rowProblem(4).toStdString();
    w->enterReading(5, "-1");
    EXPECT_TRUE(w->rowProblem(5).contains("reading -1 cd/m² at DDL 75 is not a finite luminance >= 0 cd/m²"))
        << w->rowProblem(5).toStdString();
    w->enterReading(6, "nan");
    EXPECT_FALSE(w->rowProblem(6).isEmpty());
    EXPECT_TRUE(w->save().isEmpty());
    EXPECT_TRUE(w->lastError().startsWith("not saved:")) << w->lastError().toStdString();
    // Corrected (a decimal comma is a decimal point): the flags go, the chart comes back.
    w->enterReading(3, "9,5");
    w->enterReading(4, "");
    w->enterReading(5, "");
    w->enterReading(6, "");
    EXPECT_TRUE(w->rowProblem(3).isEmpty()) << w->rowProblem(3).toStdString();
    EXPECT_TRUE(w->rowProblem(4).isEmpty());
    ASSERT_TRUE(w->conformance());
    EXPECT_EQ(w->conformance()->steps.size(), 3u);
    EXPECT_DOUBLE_EQ(w->conformance()->peak.cd_m2, 9.5);
    // An incomplete session is not saved, and the error names the missing levels.
    EXPECT_TRUE(w->save().isEmpty());
    EXPECT_TRUE(w->lastError().contains("no reading yet at DDL 60, 75")) << w->lastError().toStdString();
}

TEST_F(CalibrationWindowTest, PatternWindowShowsTheLevelOnASurround) {
    w->setDisplayName("projector-2");
    w->setCurrentRow(8);  // DDL 120
    PatternWindow* pat = w->showPattern(0);
    ASSERT_TRUE(pat);
    ASSERT_TRUE(waitFor([&] { return pat->isVisible() && pat->width() >= 320; }, 10000));
    EXPECT_EQ(pat->ddl(), 120);
    const auto check = [&](int patchGrey, int surroundGrey, const char* what) {
        QTest::qWait(50);
        const QImage img = pat->grab().toImage().convertToFormat(QImage::Format_RGB32);
        ASSERT_GE(img.width(), 320) << what;
        const QRgb centre = img.pixel(img.width() / 2, img.height() / 2);
        EXPECT_EQ(qRed(centre), patchGrey) << what;
        EXPECT_EQ(qGreen(centre), patchGrey) << what;
        EXPECT_EQ(qBlue(centre), patchGrey) << what;
        for (QPoint at : {QPoint(img.width() - 8, img.height() / 2), QPoint(img.width() / 2, img.height() - 8),
                          QPoint(8, img.height() - 8)})
            EXPECT_EQ(qGray(img.pixel(at)), surroundGrey) << what << " surround at " << at.x() << "," << at.y();
        // The patch covers 10 % of the area (TG18-LN).
        long patch = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x) patch += qRed(img.pixel(x, y)) == patchGrey;
        EXPECT_NEAR(double(patch) / (double(img.width()) * img.height()), 0.10, 0.003) << what;
    };
    // 8 bit: the DDL itself, on the library's 20 % surround (DDL 51).
    check(120, 51, "8-bit DDL 120");
    EXPECT_TRUE(pat->cornerText().startsWith("DDL 120 of 0–255 · step 9/18")) << pat->cornerText().toStdString();
    EXPECT_EQ(pat->surroundGrey(), 51);
    // The keys step through the levels; the window's buttons do the same.
    QTest::keyClick(pat, Qt::Key_Right);
    EXPECT_EQ(pat->ddl(), 135);
    EXPECT_EQ(w->currentRow(), 9);
    QTest::keyClick(pat, Qt::Key_Left);
    QTest::keyClick(pat, Qt::Key_Left);
    EXPECT_EQ(pat->ddl(), 105);
    w->next();
    EXPECT_EQ(pat->ddl(), 120);
    w->setCurrentRow(17);
    check(255, 51, "8-bit DDL 255");
    // A reading typed on the pattern window goes into the table, and the pattern moves on to the
    // next level without a reading (DDL 0, the first).
    QTest::keyClicks(pat, "312.5");
    EXPECT_TRUE(pat->cornerText().contains("reading: 312.5")) << pat->cornerText().toStdString();
    QTest::keyClick(pat, Qt::Key_Return);
    EXPECT_EQ(w->readingsTable()->item(17, 1)->text(), "312.5");
    EXPECT_EQ(pat->ddl(), 0);
    // A refused reading stays on its level and the corner says why.
    QTest::keyClicks(pat, "-2");
    QTest::keyClick(pat, Qt::Key_Enter);
    EXPECT_EQ(pat->ddl(), 0);
    EXPECT_TRUE(pat->cornerText().contains("✗ calibration session 'projector-2': reading -2 cd/m² at DDL 0"))
        << pat->cornerText().toStdString();
    QTest::keyClicks(pat, "0.4");
    QTest::keyClick(pat, Qt::Key_Enter);
    EXPECT_EQ(pat->ddl(), 15);
    w->previous();
    EXPECT_TRUE(pat->cornerText().contains("read 0.4 cd/m²")) << pat->cornerText().toStdString();
    // 10 bit: DDL 60 of 1023 is drawn as the nearest 8-bit grey, 15, and the corner says so; the
    // surround is DDL 205 of 1023 → grey 51. The 8-bit readings but DDL 0's are not levels any more.
    w->setOutputBits(10);
    EXPECT_EQ(w->readingsTable()->item(0, 1)->text(), "0.4");
    EXPECT_EQ(w->readingsTable()->item(17, 1)->text(), "");
    EXPECT_TRUE(w->findChild<QLabel*>("calibrationStatus")->text().startsWith("1 reading(s) at DDLs that are not levels"))
        << w->findChild<QLabel*>("calibrationStatus")->text().toStdString();
    EXPECT_EQ(w->patternDdls()[1], 60);
    w->setCurrentRow(1);
    check(15, 51, "10-bit DDL 60");
    EXPECT_TRUE(pat->cornerText().contains("drawn as 8-bit grey 15 on this desktop")) << pat->cornerText().toStdString();
    EXPECT_TRUE(pat->grab().save(viewer_test::artifactPath("calibration_pattern_10bit.png")));
    QTest::keyClick(pat, Qt::Key_Escape);
    EXPECT_FALSE(pat->isVisible());
}

TEST_F(CalibrationWindowTest, SaveWritesAProfileThatLoadsBackAndARecord) {
    w->setDisplayName("reading room 3");  // not a file name: saved as reading-room-3
    w->setSerial("SN-42");
    w->setDisplayClass(DisplayClass::Primary);
    w->setAmbient(0.1);
    w->setOutputBits(8);
    typeAll(gamma22);
    w->setExistingFilePolicy(CalibrationWindow::ExistingFile::NewName);
    const QString file = w->save();
    ASSERT_FALSE(file.isEmpty()) << w->lastError().toStdString();
    EXPECT_EQ(fs::path(file.toStdString()), profiles / "reading-room-3.json");

    // The profile loads back through the profile library, field for field what the library's own
    // calibration of the same readings gives.
    const ProfileLibrary lib({profiles});
    ASSERT_EQ(lib.names(), std::vector<std::string>{"reading-room-3"});
    const DisplayProfile loaded = lib.load("reading-room-3");
    std::ifstream in(file.toStdString());
    const std::string written((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(displayProfileToJson(loaded), written);
    std::vector<CurvePoint> pts;
    for (int d : tg18LuminanceLevels(255)) pts.push_back({double(d), QString(typed(gamma22(d))).toDouble()});
    const auto expected = assessGsdfCalibration(CharacteristicCurve(pts, 255, "typed"), {0.1}, DisplayClass::Primary, 8);
    ASSERT_TRUE(loaded.spec().calibration);
    EXPECT_EQ(loaded.spec().calibration->lut, expected.lut.ddl);
    EXPECT_EQ(loaded.spec().calibration->input_bits, 8);
    EXPECT_EQ(loaded.spec().calibration->display_class, "primary");
    EXPECT_NEAR(*loaded.spec().calibration->max_deviation_percent, expected.measured.maxDeviationPercent, 1e-9);
    EXPECT_EQ(loaded.spec().panel.table.size(), 18u);
    EXPECT_DOUBLE_EQ(loaded.ambient().cd_m2, 0.1);

    // The session record, in the QA history folder.
    const auto h = readSessionHistory((history + "/qa_history.jsonl").toStdString());
    ASSERT_EQ(h.entries.size(), 1u);
    EXPECT_TRUE(h.problems.empty());
    const auto& e = h.entries[0];
    EXPECT_EQ(e.displayName, "reading room 3");
    EXPECT_EQ(e.serial, "SN-42");
    EXPECT_EQ(e.displayClass, "primary");
    EXPECT_EQ(e.pass, false);
    EXPECT_NEAR(*e.maxDeviationPercent, expected.measured.maxDeviationPercent, 1e-9);
    EXPECT_EQ(e.profile, file.toStdString());
    EXPECT_EQ(e.software.rfind("hdrvr-viewer ", 0), 0u) << e.software;
    EXPECT_EQ(e.date.size(), 20u);  // YYYY-MM-DDThh:mm:ssZ
    EXPECT_EQ(e.date[10], 'T');
    ASSERT_EQ(e.readings.size(), 18u);
    for (size_t i = 0; i < pts.size(); ++i) {
        EXPECT_EQ(e.readings[i].ddl, int(pts[i].ddl));
        EXPECT_DOUBLE_EQ(e.readings[i].emitted.cd_m2, pts[i].cd_m2);
    }
    // The History tab lists it.
    EXPECT_EQ(w->historyTable()->rowCount(), 1);
    EXPECT_EQ(w->historyTable()->item(0, 2)->text(), "SN-42");
    EXPECT_EQ(w->historyTable()->item(0, 4)->text(), "FAIL");

    // Saving again never overwrites without asking: a new name, the first file untouched.
    w->enterReading(17, typed(301));
    const QString second = w->save();
    EXPECT_EQ(fs::path(second.toStdString()), profiles / "reading-room-3-2.json");
    std::ifstream again(file.toStdString());
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>()), written);
    EXPECT_EQ(lib.load("reading-room-3-2").name(), "reading-room-3-2");
    // Asked: the dialog names both choices; "Save as" takes the next free name.
    w->setExistingFilePolicy(CalibrationWindow::ExistingFile::Ask);
    QString asked;
    QTimer::singleShot(0, [&] {
        for (QWidget* top : QApplication::topLevelWidgets())
            if (auto* box = qobject_cast<QMessageBox*>(top); box && box->isVisible()) {
                asked = box->text();
                for (QAbstractButton* b : box->buttons())
                    if (b->text().startsWith("Save as")) b->click();
            }
    });
    EXPECT_EQ(fs::path(w->save().toStdString()), profiles / "reading-room-3-3.json");
    EXPECT_TRUE(asked.contains("reading-room-3.json exists already") && asked.contains("'reading-room-3-2'") == false &&
                asked.contains("'reading-room-3-3'"))
        << asked.toStdString();
    // … unless told to overwrite.
    w->setExistingFilePolicy(CalibrationWindow::ExistingFile::Overwrite);
    EXPECT_EQ(w->save(), file);
    EXPECT_NE(displayProfileToJson(lib.load("reading-room-3")), written);
    EXPECT_EQ(readSessionHistory((history + "/qa_history.jsonl").toStdString()).entries.size(), 4u);
    EXPECT_EQ(w->historyTable()->rowCount(), 4);
    // Another display's sessions are not listed under this one.
    w->setDisplayName("other display");
    EXPECT_EQ(w->historyTable()->rowCount(), 0);
    w->tabs()->setCurrentIndex(1);
    w->setDisplayName("reading room 3");
    EXPECT_TRUE(w->grab().save(viewer_test::artifactPath("calibration_history_tab.png")));
}

TEST_F(CalibrationWindowTest, ImportsReadingsThroughTheLibrarysParser) {
    // DCMTK's shipped monitor characteristic file: 256 readings, max 255, amb 1.0.
    const QString lut = "/usr/share/dcmtk/monitor.lut";
    if (!QFile::exists(lut)) GTEST_SKIP() << lut.toStdString() << " is not installed (Debian package dcmtk)";
    ASSERT_TRUE(w->importReadings(lut)) << w->lastError().toStdString();
    EXPECT_EQ(w->patternDdls().size(), 256u);
    EXPECT_EQ(w->outputBits(), 8);
    const auto m = readMeasurements(lut.toStdString());
    std::vector<CurvePoint> pts;
    for (const auto& r : m.readings) pts.push_back({double(r.ddl), r.emitted.cd_m2});
    const auto direct = assessConformance(pts, 255, {1.0}, DisplayClass::Primary);
    ASSERT_TRUE(w->conformance());
    EXPECT_NEAR(w->conformance()->maxDeviationPercent, direct.maxDeviationPercent, 1e-6);
    EXPECT_DOUBLE_EQ(w->conformance()->ambient.cd_m2, 1.0);

    // A TG18-LN CSV of 18 readings, then a broken one: the parser's error, naming the line, is shown.
    const QString dir = viewer_test::tempDir();
    {
        std::ofstream csv((dir + "/tg18.csv").toStdString());
        csv << "ddl,cd_m2\n";
        for (int d : tg18LuminanceLevels(255)) csv << d << "," << gamma22(d) << "\n";
        std::ofstream bad((dir + "/bad.csv").toStdString());
        bad << "ddl,cd_m2\n0,0.5\n15,2\n30,1.5\n";
    }
    ASSERT_TRUE(w->importReadings(dir + "/tg18.csv")) << w->lastError().toStdString();
    EXPECT_EQ(w->patternDdls().size(), 18u);
    ASSERT_TRUE(w->conformance());
    EXPECT_EQ(w->conformance()->failingSteps, 14);
    EXPECT_FALSE(w->importReadings(dir + "/bad.csv"));
    EXPECT_TRUE(w->lastError().contains("line 4")) << w->lastError().toStdString();
    EXPECT_EQ(w->patternDdls().size(), 18u) << "a refused file leaves the session as it was";
    EXPECT_EQ(w->conformance()->failingSteps, 14);
}

// The main window's Tools menu opens the session; a saved profile joins the display list at once.
TEST(CalibrationFromMainWindow, ToolsMenuAndProfileList) {
    const QString profiles = viewer_test::tempDir(), history = viewer_test::tempDir();
    qputenv("HDRVR_DISPLAY_PATH", profiles.toLocal8Bit());
    qputenv("HDRVR_CALIBRATION_HISTORY", history.toLocal8Bit());
    {
        MainWindow mw;
        mw.show();
        QAction* calibrate = nullptr;
        for (QAction* a : mw.menuBar()->actions())
            if (a->menu() && a->text() == "&Tools")
                for (QAction* b : a->menu()->actions())
                    if (b->text().startsWith("&Calibrate display")) calibrate = b;
        ASSERT_TRUE(calibrate) << "Tools → Calibrate display… is missing";
        EXPECT_EQ(calibrate->shortcut(), QKeySequence(Qt::CTRL | Qt::Key_K));
        calibrate->trigger();
        CalibrationWindow* cw = mw.calibrationWindow();
        ASSERT_TRUE(cw);
        EXPECT_TRUE(cw->isVisible());
        cw->setDisplayName("lab-gsdf");
        cw->setAmbient(0.2);
        const auto L = gsdfDisplay(0.6, 450, 0.2, 255);
        for (int d : cw->patternDdls()) cw->enterReading(cw->currentRow(), typed(L(d)));
        ASSERT_TRUE(cw->conformance() && cw->conformance()->pass);
        const QString file = cw->save();
        ASSERT_EQ(file, profiles + "/lab-gsdf.json") << cw->lastError().toStdString();
        auto* box = mw.findChild<QComboBox*>("profileBox");
        ASSERT_TRUE(box);
        EXPECT_GE(box->findText("lab-gsdf"), 0);
        mw.setProfile("lab-gsdf");
        EXPECT_EQ(mw.profile().name(), "lab-gsdf");
        ASSERT_TRUE(mw.profile().spec().calibration);
        EXPECT_EQ(mw.profile().spec().calibration->function, "gsdf");
        mw.close();
    }
    qunsetenv("HDRVR_DISPLAY_PATH");
    qunsetenv("HDRVR_CALIBRATION_HISTORY");
}

}  // namespace
