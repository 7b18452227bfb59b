// Display calibration: readers, characteristic curve, GSDF LUT against DCMTK's dcmdspfn, synthetic
// displays through the conformance report, calibrated profiles and the session state.
#include "hdr/calibration/calibration.h"
#include "hdr/io/calibration_json.h"
#include "hdr/display/characteristic_curve.h"
#include "hdr/calibration/conformance.h"
#include "core/error.h"
#include "hdr/perception/gsdf.h"
#include "hdr/display/measurements.h"
#include "hdr/io/profile_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace hdrvr;

namespace {

const fs::path kDcmtkData = HDRVR_DCMTK_DATA;
const std::string kDcmdspfn = HDRVR_DCMDSPFN;

fs::path scratchDir() { return fs::temp_directory_path() / ("hdrvr_calibration_test_" + std::to_string(::getpid())); }

fs::path scratch(const std::string& name) {
    const fs::path f = scratchDir() / name;
    fs::create_directories(f.parent_path());
    return f;
}

// The scratch folder goes when the tests end.
class ScratchCleanup : public ::testing::Environment {
public:
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(scratchDir(), ec);
    }
};
[[maybe_unused]] const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

// A synthetic display: emitted luminance per DDL, sampled at `levels` TG18 levels.
std::vector<CurvePoint> sample(const std::function<double(double)>& L, int maxDdl, int levels = 18) {
    std::vector<CurvePoint> out;
    for (int d : tg18LuminanceLevels(maxDdl, levels)) out.push_back({double(d), L(d)});
    return out;
}

// A perfectly GSDF-calibrated display between emitted black and peak, with ambient `amb`.
std::function<double(double)> gsdfDisplay(double black, double peak, double amb, int maxDdl) {
    const double j0 = gsdfIndex({black + amb}).value, j1 = gsdfIndex({peak + amb}).value;
    return [=](double d) { return gsdfLuminance({j0 + d / maxDdl * (j1 - j0)}).cd_m2 - amb; };
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Readers

TEST(Measurements, ReadsDcmtksShippedMonitorFiles) {
    const auto mon = readMeasurements(kDcmtkData / "monitor.lut");
    EXPECT_EQ(mon.maxDdl, 255);
    ASSERT_TRUE(mon.ambient_cd_m2);
    EXPECT_DOUBLE_EQ(*mon.ambient_cd_m2, 1.0);
    EXPECT_EQ(mon.readings.size(), 256u);
    EXPECT_DOUBLE_EQ(mon.readings.front().emitted.cd_m2, 0.18626);
    EXPECT_DOUBLE_EQ(mon.readings.back().emitted.cd_m2, 115.94726);
    const auto cam = readMeasurements(kDcmtkData / "camera.lut");
    EXPECT_EQ(cam.maxDdl, 4095);
    EXPECT_FALSE(cam.ambient_cd_m2);
    EXPECT_EQ(cam.readings.size(), 16u);
    // Hardcopy files hold optical densities: refused with the reason.
    EXPECT_NE(errorOf([] { readMeasurements(kDcmtkData / "printer.lut"); }).find("line 9: has an illumination"),
              std::string::npos)
        << errorOf([] { readMeasurements(kDcmtkData / "printer.lut"); });
}

TEST(Measurements, CsvWithHeaderCommentsAndSeparators) {
    const auto m = parseMeasurementsCsv("# photometer X, 2026-12-12\nddl,cd_m2\n0,0.5\n128;40.25 # mid\n\n255\t300\n", "a.csv");
    ASSERT_EQ(m.readings.size(), 3u);
    EXPECT_EQ(m.maxDdl, 255);
    EXPECT_EQ(m.readings[1].ddl, 128);
    EXPECT_DOUBLE_EQ(m.readings[1].emitted.cd_m2, 40.25);
    EXPECT_EQ(m.readings[2].line, 6);
    EXPECT_EQ(parseMeasurementsCsv("0,1\n1000,500\n", "b.csv").maxDdl, 1023);
}

// Editors on Windows write a UTF-8 byte order mark; both formats read the same with it.
TEST(Measurements, AByteOrderMarkIsReadAsNothing) {
    const auto csv = parseMeasurementsCsv("\xEF\xBB\xBF" "0,0.5\n128,40\n255,300\n", "bom.csv");
    ASSERT_EQ(csv.readings.size(), 3u);
    const auto lut = parseDcmtkCharacteristic("\xEF\xBB\xBFmax 255\n0 0.5\n128 40\n255 300\n", "bom.lut");
    ASSERT_EQ(lut.readings.size(), 3u);
    EXPECT_EQ(lut.maxDdl, 255);
}

// Each broken file is written by the test, read back through readMeasurements, and must name the file,
// the line and the value.
TEST(Measurements, BadFilesNameTheLine) {
    struct Row {
        const char* name;
        const char* text;
        const char* expected;  // a fragment of the message
    };
    const Row rows[] = {
        {"empty.csv", "", "no readings found"},
        {"comments-only.csv", "# nothing\n\nddl,cd_m2\n", "no readings found"},
        {"one-point.csv", "ddl,cd_m2\n0,0.5\n", "line 2: only one reading (DDL 0)"},
        {"negative.csv", "0,0.5\n128,-3\n255,300\n", "line 2: luminance -3 cd/m² is negative"},
        {"nan.csv", "0,0.5\n128,nan\n255,300\n", "line 2: luminance nan is NaN"},
        {"inf.csv", "0,0.5\n128,inf\n255,300\n", "line 2: luminance inf is infinite"},
        {"non-monotone.csv", "0,0.5\n64,20\n128,15\n255,300\n",
         "line 3: luminance 15 cd/m² at DDL 128 is not above 20 cd/m² at DDL 64 (line 2)"},
        {"ddl-order.csv", "0,0.5\n128,20\n64,30\n255,300\n", "line 3: DDL 64 does not increase"},
        {"ddl-fraction.csv", "0,0.5\n12.5,20\n255,300\n", "line 2: DDL 12.5 is not an integer"},
        {"text.csv", "0,0.5\n12,bright\n255,300\n", "line 2: luminance 'bright' is not a number"},
        {"three-fields.csv", "0,0.5,1\n", "line 1: '0,0.5,1' has 3 fields"},
        {"beyond-max.lut", "max 255\n0 0.5\n128 40\n300 310\n", "line 4: DDL 300 is beyond the maximum DDL 255"},
        {"no-max.lut", "0 0.5\n255 300\n", "line 1: reading before the `max` line"},
        {"nan.lut", "max 255\n0 0.5\n128 NaN\n255 300\n", "line 3: luminance NaN is NaN"},
        {"empty.lut", "# nothing here\n", "no `max N` line"},
        {"one-point.lut", "max 255\namb 1\n0 0.5\n", "line 3: only one reading"},
        {"negative-amb.lut", "max 255\namb -1\n0 0.5\n255 300\n", "line 2: amb '-1' is not a finite ambient"},
        {"non-monotone.lut", "max 255\n0 0.5\n100 50\n200 50\n255 300\n", "line 4: luminance 50 cd/m² at DDL 200 is not above 50"},
        // A spike is blamed on its own line, not on the correct reading after it.
        {"spike.csv", "0,0.5\n64,20\n128,200\n160,60\n192,100\n255,300\n", "line 3: luminance 200 cd/m² at DDL 128 is above the readings after it"},
        {"ambiguous.csv", "0,0.5\n64,20\n128,15\n255,300\n", "one of lines 2 and 3 is wrong"},
        {"one-point-minimum.csv", "0,0.5\n", "expected at least 2 (black and peak) for PQ tracking and 5 for a characteristic curve"},
        // The bytes of a binary file are quoted with its control characters escaped, never sent to the terminal.
        {"binary.csv", "0,0.5\n\x1b[2J\x07,\x01\n", "line 2: DDL '\\x1B[2J\\x07' is not a number"},
    };
    for (const auto& r : rows) {
        const fs::path f = scratch(r.name);
        std::ofstream(f) << r.text;
        const std::string msg = errorOf([&] { readMeasurements(f); });
        EXPECT_NE(msg.find(f.string()), std::string::npos) << r.name << ": " << msg;
        EXPECT_NE(msg.find(r.expected), std::string::npos) << r.name << ": got «" << msg << "», expected «" << r.expected << "»";
    }
    EXPECT_NE(errorOf([] { readMeasurements("/nonexistent/x.csv"); }).find("cannot be opened"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------
// Characteristic curve

TEST(CharacteristicCurve, InterpolatesMonotonicallyThroughTheReadings) {
    // A gamma-2.2 panel read at the 18 TG18-LN levels: the interpolation passes through each reading,
    // stays monotone between them, and its inverse finds each DDL again.
    const auto pts = sample([](double d) { return 0.5 + 299.5 * std::pow(d / 255, 2.2); }, 255, 18);
    const CharacteristicCurve c(pts, 255, "gamma");
    for (const auto& p : pts) EXPECT_DOUBLE_EQ(c.at(p.ddl).cd_m2, p.cd_m2);
    double prev = -1, worstJnd = 0, worstJndAbove60 = 0;
    for (double d = 0; d <= 255; d += 0.25) {
        const double L = c.at(d).cd_m2;
        EXPECT_GT(L, prev) << d;
        prev = L;
        EXPECT_NEAR(c.ddlFor({L}), d, 1e-6) << d;
        // Against the truth, in JND (the perceived error): the first segment (DDL 0–15), where the
        // black offset bends the curve most, is worst; above DDL 60 the readings pin it down.
        const double truth = 0.5 + 299.5 * std::pow(d / 255, 2.2);
        const double e = std::abs(gsdfIndex({L}).value - gsdfIndex({truth}).value);
        (d < 60 ? worstJnd : worstJndAbove60) = std::max(d < 60 ? worstJnd : worstJndAbove60, e);
    }
    EXPECT_LT(worstJnd, 6.0);
    EXPECT_LT(worstJndAbove60, 0.5);
    std::cout << "[ figures ] 18 readings of a gamma-2.2 panel: interpolation within " << worstJnd
              << " JND of the truth below DDL 60, " << worstJndAbove60 << " JND above\n";
    EXPECT_EQ(c.nearestDdl({c.at(100.4).cd_m2}), 100);
    EXPECT_EQ(c.nearestDdl({c.at(100.6).cd_m2}), 101);
    EXPECT_EQ(c.ddlFor({0.0}), 0.0);
    EXPECT_EQ(c.ddlFor({1e6}), 255.0);
    EXPECT_EQ(c.at(-5).cd_m2, c.black().cd_m2);
    EXPECT_EQ(c.at(std::nan("")).cd_m2, c.black().cd_m2);
}

TEST(CharacteristicCurve, RefusesNonMonotoneAndSparseListingThePoints) {
    const std::vector<CurvePoint> dip = {{0, 1}, {64, 20}, {128, 18}, {160, 17}, {200, 90}, {255, 200}};
    const auto m1 = errorOf([&] { CharacteristicCurve(dip, 255, "dip.csv"); });
    EXPECT_NE(m1.find("(DDL 64, 20 cd/m²) → (DDL 128, 18 cd/m²) does not increase"), std::string::npos) << m1;
    EXPECT_NE(m1.find("(DDL 128, 18 cd/m²) → (DDL 160, 17 cd/m²)"), std::string::npos) << m1;
    const std::vector<CurvePoint> gap = {{0, 1}, {16, 2}, {32, 3}, {48, 4}, {250, 250}, {255, 260}};
    const auto m2 = errorOf([&] { CharacteristicCurve(gap, 255, "gap.csv"); });
    EXPECT_NE(m2.find("too sparse: gaps wider than 63.75 DDL"), std::string::npos) << m2;
    EXPECT_NE(m2.find("(DDL 48, 4 cd/m²) → (DDL 250, 250 cd/m²)"), std::string::npos) << m2;
    const auto m3 = errorOf([] { CharacteristicCurve({{0, 1}, {128, 50}, {255, 200}}, 255, "three.csv"); });
    EXPECT_NE(m3.find("too sparse: 3 readings; expected at least 5"), std::string::npos) << m3;
    // A reading of 0 at black is the photometer's floor, named as such (it was reported as a
    // "display profile" error when the calibrated profile was built).
    const auto m0 = errorOf([] { CharacteristicCurve({{0, 0}, {64, 5}, {128, 20}, {192, 50}, {255, 90}}, 255, "zero.csv"); });
    EXPECT_NE(m0.find("zero.csv: the darkest reading, 0 cd/m² at DDL 0, is below what the photometer measures"), std::string::npos) << m0;
    const auto m4 = errorOf([] { CharacteristicCurve({{0, 1}, {50, 5}, {100, 20}, {150, 50}, {200, 90}}, 255, "short.csv"); });
    EXPECT_NE(m4.find("span DDL 0..200; expected them to include black (DDL 0) and peak (DDL 255)"), std::string::npos) << m4;
}

// ---------------------------------------------------------------------------------------------------
// GSDF LUT against DCMTK's dcmdspfn

namespace {
struct DcmtkCurves {
    std::vector<double> cc, gsdf, psc;  // per DDL / p-value: CC (with ambient), GSDF target, PSC
};

// Runs dcmdspfn on a monitor characteristic file and parses its table (DDL CC GSDF PSC).
DcmtkCurves runDcmdspfn(const fs::path& lut, double ambient, const std::string& tag) {
    const fs::path out = scratch(tag + ".txt");
    const std::string cmd = "'" + kDcmdspfn + "' +Im '" + lut.string() + "' +Ca " + std::to_string(ambient) + " +Og '" +
                            out.string() + "' > '" + out.string() + ".log' 2>&1";
    const int rc = std::system(cmd.c_str());
    EXPECT_EQ(rc, 0) << cmd;
    std::ifstream in(out);
    DcmtkCurves c;
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#' || line[0] == 'D') continue;
        std::istringstream s(line);
        double d, cc, g, p;
        if (s >> d >> cc >> g >> p) {
            c.cc.push_back(cc);
            c.gsdf.push_back(g);
            c.psc.push_back(p);
        }
    }
    return c;
}

// DCMTK writes PSC = CC[LUT[p]]; the LUT's DDL is where CC takes that value (CC strictly increases).
int dcmtkDdlOf(const DcmtkCurves& c, double psc) {
    const auto it = std::lower_bound(c.cc.begin(), c.cc.end(), psc - 5e-7);
    return int(it - c.cc.begin());
}
}  // namespace

// Tolerance: ±1 DDL wherever both tables pick a neighbour of the same target. Two systematic
// differences are expected and measured here:
//  - DCMTK takes J(L'min), J(L'max) from PS3.14 Eq. 2, hdrvr from the exact inverse of Eq. 1; the
//    two disagree by < 0.1 JND, so DCMTK's targets are off its own L'min/L'max by that much (its GSDF
//    column at p = 0 is 1.186045 cd/m², not the measured 1.18626);
//  - with sparse readings (camera.lut: 16 over 4096 DDLs) DCMTK interpolates with a natural cubic
//    spline and hdrvr with Fritsch–Carlson; the LUTs then differ where the interpolants differ.
// Dense readings (monitor.lut, every DDL measured): the LUTs are identical (0 of 256 entries differ;
// asserted ±1 DDL) and the targets are within 0.1 JND. Sparse readings (camera.lut): see below.
TEST(GsdfLut, AgreesWithDcmdspfnOnDcmtksMonitorFile) {
    const auto m = readMeasurements(kDcmtkData / "monitor.lut");
    const CharacteristicCurve curve(m);
    for (double amb : {1.0, 0.0, 5.0}) {
        const auto ref = runDcmdspfn(kDcmtkData / "monitor.lut", amb, "monitor-" + std::to_string(int(amb)));
        ASSERT_EQ(ref.psc.size(), 256u);
        const auto lut = gsdfCalibrationLut(curve, {amb}, 8);
        int maxDdlDiff = 0, differing = 0;
        double maxJndDiff = 0, maxTargetJnd = 0;
        for (int p = 0; p < 256; ++p) {
            const int theirs = dcmtkDdlOf(ref, ref.psc[p]);
            const int d = std::abs(theirs - lut.ddl[p]);
            maxDdlDiff = std::max(maxDdlDiff, d);
            differing += d != 0;
            const double jOurs = gsdfIndex({curve.at(lut.ddl[p]).cd_m2 + amb}).value;
            const double jTheirs = gsdfIndex({ref.psc[p]}).value;
            maxJndDiff = std::max(maxJndDiff, std::abs(jOurs - jTheirs));
            maxTargetJnd = std::max(maxTargetJnd, std::abs(gsdfIndex({ref.gsdf[p]}).value - gsdfIndex({lut.target_cd_m2[p]}).value));
            EXPECT_LE(d, 1) << "ambient " << amb << " p " << p << ": dcmdspfn DDL " << theirs << ", hdrvr " << lut.ddl[p];
        }
        EXPECT_LT(maxJndDiff, 0.1) << "ambient " << amb;
        EXPECT_LT(maxTargetJnd, 0.1) << "ambient " << amb;  // Eq. 2 vs exact inverse of Eq. 1
        std::cout << "[ figures ] monitor.lut ambient " << amb << " cd/m²: " << differing << "/256 entries differ, max "
                  << maxDdlDiff << " DDL, max " << maxJndDiff << " JND in selected luminance, targets max "
                  << maxTargetJnd << " JND apart\n";
    }
}

TEST(GsdfLut, AgreesWithDcmdspfnOnDcmtksSparseCameraFile) {
    const auto m = readMeasurements(kDcmtkData / "camera.lut");
    const CharacteristicCurve curve(m);
    const double amb = 0.5;
    const auto ref = runDcmdspfn(kDcmtkData / "camera.lut", amb, "camera");
    ASSERT_EQ(ref.psc.size(), 4096u);
    // dcmdspfn's CC column is its spline through the readings (plus ambient): compare interpolants.
    const auto jOurCurve = [&](int d) { return gsdfIndex({curve.at(d).cd_m2 + amb}).value; };
    std::vector<double> curveJnd(4096);
    double maxCurveJnd = 0;
    int worstDdl = 0;
    for (int d = 0; d < 4096; ++d) {
        curveJnd[d] = std::abs(gsdfIndex({ref.cc[d]}).value - jOurCurve(d));
        if (curveJnd[d] > maxCurveJnd) maxCurveJnd = curveJnd[d], worstDdl = d;
    }
    const auto lut = gsdfCalibrationLut(curve, {amb}, 12);
    int maxDdlDiffWhereCurvesAgree = 0, compared = 0;
    double worstInSteps = 0;
    for (int p = 0; p < 4096; ++p) {
        const int theirs = dcmtkDdlOf(ref, ref.psc[p]), ours = lut.ddl[p];
        // Where the two interpolants agree within 0.25 JND, the LUTs agree within ±4 DDL (of 4095:
        // at the bright end one DDL is ~0.05 JND, so 0.25 JND of interpolant difference is ~4 DDL).
        if (curveJnd[ours] < 0.25 && curveJnd[theirs] < 0.25) {
            ++compared;
            maxDdlDiffWhereCurvesAgree = std::max(maxDdlDiffWhereCurvesAgree, std::abs(theirs - ours));
        }
        // Everywhere, each LUT reaches the (common) target within one DDL step of its own curve, in
        // JND: |J(selected, hdrvr) − J(selected, dcmdspfn)| <= the local JND size of one DDL.
        const double step = jOurCurve(std::min(ours + 1, 4095)) - jOurCurve(std::max(ours - 1, 0));
        const double diff = std::abs(jOurCurve(ours) - gsdfIndex({ref.psc[p]}).value);
        worstInSteps = std::max(worstInSteps, diff / std::max(step, 1e-9));
    }
    EXPECT_LE(maxDdlDiffWhereCurvesAgree, 4);
    EXPECT_GT(compared, 1000);
    EXPECT_LE(worstInSteps, 1.2);
    // The interpolants part most where DCMTK's natural cubic spline flattens between the readings at
    // DDL 2794 and 3758 (it is nearly level around DDL 3000; Fritsch–Carlson is not). Bounded, not zero.
    EXPECT_GT(worstDdl, 2794);
    EXPECT_LT(worstDdl, 3758);
    EXPECT_LT(maxCurveJnd, 8.0);
    std::cout << "[ figures ] camera.lut ambient 0.5 cd/m²: interpolants max " << maxCurveJnd << " JND apart (DDL "
              << worstDdl << "); where they agree (" << compared << "/4096 entries) the LUTs are within "
              << maxDdlDiffWhereCurvesAgree << " DDL; selected luminance within " << worstInSteps
              << " × the local 2-DDL JND span\n";
}

TEST(GsdfLut, EqualInputStepsAreEqualJndSteps) {
    // A dense gamma-2.2 panel, 10-bit DDLs; for 8-, 10- and 12-bit inputs each LUT entry lands within
    // half a DDL step of its JND target, and the end points are black and peak.
    const auto pts = sample([](double d) { return 0.4 + 399.6 * std::pow(d / 1023, 2.2); }, 1023, 65);
    const CharacteristicCurve c(pts, 1023, "gamma10");
    for (int bits : {8, 10, 12}) {
        const auto lut = gsdfCalibrationLut(c, {0.3}, bits);
        const int n = 1 << bits;
        ASSERT_EQ(lut.ddl.size(), size_t(n));
        EXPECT_EQ(lut.ddl.front(), 0);
        EXPECT_EQ(lut.ddl.back(), 1023);
        EXPECT_TRUE(std::is_sorted(lut.ddl.begin(), lut.ddl.end()));
        double worst = 0;
        for (int p = 0; p < n; ++p) {
            const double jTarget = lut.jndMin + double(p) / (n - 1) * (lut.jndMax - lut.jndMin);
            const double jGot = gsdfIndex({c.at(lut.ddl[p]).cd_m2 + 0.3}).value;
            const double jStep = gsdfIndex({c.at(std::min(lut.ddl[p] + 1, 1023)).cd_m2 + 0.3}).value -
                                 gsdfIndex({c.at(std::max(lut.ddl[p] - 1, 0)).cd_m2 + 0.3}).value;
            worst = std::max(worst, std::abs(jGot - jTarget) / (0.5 * jStep));
        }
        EXPECT_LE(worst, 1.0 + 1e-6) << bits << " bit: error as a multiple of half the local DDL step";
    }
    EXPECT_NE(errorOf([&] { gsdfCalibrationLut(c, {-1}, 8); }).find("ambient -1"), std::string::npos);
    EXPECT_NE(errorOf([&] { gsdfCalibrationLut(c, {0}, 0); }).find("input bits 0"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------
// Synthetic displays through the conformance report

TEST(Conformance, PerfectGsdfDisplayPasses) {
    const double amb = 0.2;
    for (int levels : {18, 256}) {
        const auto pts = sample(gsdfDisplay(0.5, 500, amb, 255), 255, levels);
        const auto r = assessConformance(pts, 255, {amb}, DisplayClass::Primary);
        EXPECT_LT(r.maxDeviationPercent, 1e-6) << levels;
        EXPECT_TRUE(r.contrastPass);
        EXPECT_TRUE(r.pass);
        EXPECT_NEAR(r.luminanceRatio, 500.2 / 0.7, 1e-9);
        EXPECT_EQ(r.steps.size(), size_t(levels - 1));
        EXPECT_NEAR(r.ambientToBlack, 0.4, 1e-12);
    }
}

// Gamma 2.2 between 0.5 and 300 cd/m² (ambient 0.1): the classic uncalibrated desktop panel. At the
// 18 TG18-LN levels its low-mid steps have far more contrast per JND than the GSDF (+51 % at DDL
// 15→30), its bright steps far less (−43 % at 240→255); only the steps around DDL 75–120 are within
// ±10 %. Margin asserted: the worst step is 45–55 % off, 4.5–5.5× the primary tolerance.
TEST(Conformance, Gamma22PanelFailsPrimary) {
    const auto pts = sample([](double d) { return 0.5 + 299.5 * std::pow(d / 255, 2.2); }, 255);
    const auto r = assessConformance(pts, 255, {0.1}, DisplayClass::Primary);
    EXPECT_FALSE(r.contrastPass);
    EXPECT_FALSE(r.pass);
    EXPECT_GT(r.maxDeviationPercent, 45.0);
    EXPECT_LT(r.maxDeviationPercent, 55.0);
    ASSERT_EQ(r.steps.size(), 17u);
    EXPECT_NEAR(r.steps[1].deviationPercent, r.maxDeviationPercent, 1e-9);  // DDL 15→30, too much contrast
    EXPECT_LT(r.steps.back().deviationPercent, -40.0);                      // DDL 240→255, too little
    EXPECT_TRUE(r.steps[6].pass);                                           // DDL 90→105
    EXPECT_EQ(r.failingSteps, 14);
    std::cout << "[ figures ] gamma 2.2 panel: max deviation " << r.maxDeviationPercent << " %, " << r.failingSteps
              << "/17 steps fail primary (±10 %)\n";
    // After GSDF calibration through an 8-bit LUT, the predicted re-measurement passes.
    const CharacteristicCurve c(sample([](double d) { return 0.5 + 299.5 * std::pow(d / 255, 2.2); }, 255, 256), 255, "g");
    const auto lut = gsdfCalibrationLut(c, {0.1}, 8);
    const auto after = assessConformance(predictedCalibratedLevels(c, lut), 255, {0.1}, DisplayClass::Primary);
    // The residual is the 8-bit DDL quantization (measured 6.6 % at 15→30, where one DDL is ~4 % of
    // the step's luminance change): it passes primary.
    EXPECT_TRUE(after.contrastPass) << after.maxDeviationPercent;
    EXPECT_LT(after.maxDeviationPercent, 10.0);
}

// A GSDF display with a smooth 15 % luminance bump (raised cosine) over DDL 100..180: the steps inside
// the bump fail primary, every step outside passes with ~0 %.
TEST(Conformance, BumpFailsExactlyWhereItIs) {
    const auto base = gsdfDisplay(0.8, 600, 0.3, 255);
    const double a = 100, b = 180;
    const auto bumped = [&](double d) {
        const double w = (d > a && d < b) ? 0.5 * (1 - std::cos(2 * M_PI * (d - a) / (b - a))) : 0.0;
        return base(d) * (1 + 0.15 * w);
    };
    const auto r = assessConformance(sample(bumped, 255), 255, {0.3}, DisplayClass::Primary);
    EXPECT_FALSE(r.contrastPass);
    int failing = 0;
    for (const auto& s : r.steps) {
        const bool inside = s.levelHigh > a && s.levelLow < b;
        if (!inside) {
            EXPECT_TRUE(s.pass) << s.levelLow << "→" << s.levelHigh;
            EXPECT_LT(std::abs(s.deviationPercent), 1e-6) << s.levelLow << "→" << s.levelHigh;
        }
        if (!s.pass) {
            ++failing;
            EXPECT_TRUE(inside) << s.levelLow << "→" << s.levelHigh << " fails outside the bump";
        }
    }
    EXPECT_GE(failing, 2);  // rising and falling flank
    // Secondary (±20 %): the 15 % bump's flanks still fail there.
    const auto r2 = assessConformance(sample(bumped, 255), 255, {0.3}, DisplayClass::Secondary);
    std::cout << "[ figures ] 15 % bump over DDL 100..180: " << failing << " steps fail primary, max deviation "
              << r.maxDeviationPercent << " %; secondary fails " << r2.failingSteps << "\n";
}

TEST(Conformance, LuminanceRatioAndAmbientRules) {
    // 0.3 cd/m² black, 60 cd/m² peak, 0.25 cd/m² ambient: ratio 60.25/0.55 ≈ 110 (fails primary's 250,
    // passes secondary's 100); ambient/black = 0.83 > 1/1.5 fails TG270.
    const auto pts = sample(gsdfDisplay(0.3, 60, 0.25, 255), 255);
    const auto p = assessConformance(pts, 255, {0.25}, DisplayClass::Primary);
    EXPECT_TRUE(p.contrastPass);
    EXPECT_FALSE(p.luminanceRatioPass);
    EXPECT_FALSE(p.ambientPass);
    EXPECT_FALSE(p.ambientTg18Ok);
    EXPECT_FALSE(p.pass);
    const auto s = assessConformance(pts, 255, {0.25}, DisplayClass::Secondary);
    EXPECT_TRUE(s.luminanceRatioPass);
    // Ambient 0.15 cd/m² on 0.3 cd/m² black: ratio 0.5 passes TG270 (≤ 0.667) but not TG18 (< 0.25).
    const auto q = assessConformance(sample(gsdfDisplay(0.3, 600, 0.15, 255), 255), 255, {0.15}, DisplayClass::Primary);
    EXPECT_TRUE(q.ambientPass);
    EXPECT_FALSE(q.ambientTg18Ok);
    EXPECT_TRUE(q.pass);
    EXPECT_NE(errorOf([] { assessConformance({{0, 1}}, 255, {0}, DisplayClass::Primary); }).find("expected at least 2"),
              std::string::npos);
    EXPECT_NE(errorOf([] { displayClassFromString("tertiary"); }).find("expected one of: primary, secondary"),
              std::string::npos);
}

// ---------------------------------------------------------------------------------------------------
// Profiles and sessions

TEST(CalibratedProfile, LoadsBackIdentically) {
    const auto m = readMeasurements(kDcmtkData / "monitor.lut");
    const CharacteristicCurve curve(m);
    for (int bits : {8, 10}) {
        const auto lut = gsdfCalibrationLut(curve, {1.0}, bits);
        CalibrationMetadata meta{"2026-12-12T09:30:00Z", "monitor.lut", DisplayClass::Secondary, 43.25, 3.5};
        const auto p = calibratedProfile("dcmtk-monitor", "DCMTK sample monitor", curve, lut, meta);
        const std::string json = displayProfileToJson(p);
        const fs::path f = scratch("profile-" + std::to_string(bits) + ".json");
        std::ofstream(f) << json;
        const auto q = loadDisplayProfile(f);
        EXPECT_EQ(displayProfileToJson(q), json);
        ASSERT_TRUE(q.spec().calibration);
        EXPECT_EQ(*q.spec().calibration, *p.spec().calibration);
        EXPECT_EQ(q.spec().panel.table, p.spec().panel.table);
        EXPECT_EQ(q.spec().ambient_cd_m2, 1.0);
        EXPECT_EQ(q.jndMin().value, p.jndMin().value);
        EXPECT_EQ(q.jndSteps(), p.jndSteps());
        for (double d = 0; d <= 255; d += 0.5) ASSERT_EQ(q.panelOutput(d), p.panelOutput(d)) << d;
        // The profile's Table model interpolates as the characteristic curve does.
        for (double d = 0; d <= 255; d += 0.5)
            EXPECT_NEAR(p.panelOutput(d), (curve.at(d).cd_m2 - curve.black().cd_m2) / (curve.peak().cd_m2 - curve.black().cd_m2), 1e-12);
    }
    // Validation of the calibration block.
    const auto bad = [](const std::string& cal) {
        return errorOf([&] {
            parseDisplayProfile(R"({"name":"t","kind":"sdr","peak_cd_m2":300,"black_cd_m2":0.5,"panel":{"response":"gamma","bits":2},"calibration":)" + cal + "}", "t.json");
        });
    };
    EXPECT_NE(bad(R"({"function":"gsdf","input_bits":2,"lut":[0,1,2]})").find("expected 2^2 = 4"), std::string::npos);
    EXPECT_NE(bad(R"({"function":"gsdf","input_bits":2,"lut":[0,2,1,3]})").find("calibration.lut[2] 1 is below"), std::string::npos);
    EXPECT_NE(bad(R"({"function":"gsdf","input_bits":2,"lut":[0,1,2,4]})").find("calibration.lut[3] 4 is not a drive level in 0..3"), std::string::npos);
    EXPECT_NE(bad(R"({"function":"srgb","input_bits":2,"lut":[0,1,2,3]})").find("'srgb' is not one of: gsdf, pq"), std::string::npos);
    EXPECT_NE(bad(R"({"function":"gsdf","input_bits":2,"lut":[0,1,2,3],"colour":1})").find("calibration.colour is not a known field"), std::string::npos);
    EXPECT_EQ(bad(R"({"function":"gsdf","input_bits":2,"lut":[0,1,2,3]})"), "(no error)");
}

TEST(CalibrationSession, DrivesAnInteractiveMeasurement) {
    CalibrationSession s("reading-room-2", std::string("SN 1234"), 255, {0.2}, DisplayClass::Primary);
    ASSERT_EQ(s.patternDdls().size(), 18u);
    EXPECT_EQ(s.patternDdls()[1], 15);
    EXPECT_EQ(s.patternDdls().back(), 255);
    EXPECT_FALSE(s.conformance());
    const auto L = gsdfDisplay(0.6, 450, 0.2, 255);
    while (auto d = s.nextDdl()) {
        s.record(*d, {L(*d)});
        if (*d == 15) {
            const auto partial = s.conformance();
            ASSERT_TRUE(partial);
            EXPECT_EQ(partial->steps.size(), 1u);
        }
    }
    EXPECT_TRUE(s.complete());
    const auto r = s.conformance();
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->pass);
    EXPECT_LT(r->maxDeviationPercent, 1e-6);
    const CharacteristicCurve c(s.measurements());
    EXPECT_EQ(c.points().size(), 18u);
    EXPECT_NE(errorOf([&] { s.record(16, {3}); }).find("DDL 16 is not a pattern level; expected one of: 0, 15, 30"), std::string::npos);
    EXPECT_NE(errorOf([&] { s.record(15, {-1}); }).find("reading -1 cd/m² at DDL 15"), std::string::npos);
    // The pattern a GUI shows for each level: 20 % surround, centred patch of 10 % of the area.
    const auto pat = tg18LnPattern(640, 400, 255, 255);
    ASSERT_EQ(pat.size(), 640u * 400u);
    const size_t patch = size_t(std::count(pat.begin(), pat.end(), std::uint16_t(255)));
    EXPECT_NEAR(double(patch) / pat.size(), 0.10, 0.002);
    EXPECT_EQ(pat[0], 51);
    EXPECT_EQ(pat[200 * 640 + 320], 255);
    EXPECT_EQ(tg18LnPattern(64, 64, 0, 1023)[0], 205);
    EXPECT_NE(errorOf([] { tg18LnPattern(64, 64, 300, 255); }).find("DDL 300 is not in 0..255"), std::string::npos);
    EXPECT_EQ(tg18LuminanceLevels(1023).at(1), 60);
    EXPECT_EQ(tg18LuminanceLevels(4095).at(17), 4095);
    EXPECT_EQ(utcTimestamp().size(), 20u);
}

// What the viewer's session window shows while readings come in: the row that breaks monotonicity,
// how many readings the chart still needs, and the finished calibration (the same assessment as
// `hdrvr calibrate`).
TEST(CalibrationSession, IssuesCountdownAndFinish) {
    CalibrationSession s("room-3", std::nullopt, 255, {0.2}, DisplayClass::Secondary);
    EXPECT_EQ(s.readingsBeforeConformance(), 2);
    s.record(30, {5});
    EXPECT_EQ(s.readingsBeforeConformance(), 1);  // DDL 0 still missing
    s.record(0, {0.6});
    EXPECT_EQ(s.readingsBeforeConformance(), 0);
    EXPECT_TRUE(s.conformance());
    s.record(45, {4.5});  // below DDL 30's reading
    ASSERT_EQ(s.issues().size(), 1u);
    EXPECT_EQ(s.issues()[0].ddl, 45);
    EXPECT_NE(s.issues()[0].message.find("reading 4.5 cd/m² at DDL 45 does not exceed 5 cd/m² at DDL 30"), std::string::npos);
    EXPECT_FALSE(s.conformance());
    s.record(45, {5});  // equal is not an increase either
    EXPECT_EQ(s.issues().size(), 1u);
    s.record(45, {7});
    EXPECT_TRUE(s.issues().empty());
    EXPECT_EQ(s.unmeasuredDdls().size(), 15u);
    EXPECT_NE(errorOf([&] { s.finish(8, "room-3", "2026-12-12T10:00:00Z"); }).find("no reading yet at DDL 15, 60, 75"),
              std::string::npos);

    const auto L = gsdfDisplay(0.6, 450, 0.2, 255);
    for (int d : s.patternDdls()) s.record(d, {L(d)});
    const auto out = s.finish(10, "room-3", "2026-12-12T10:00:00Z");
    EXPECT_EQ(out.assessment.lut.inputBits, 10);
    EXPECT_EQ(out.assessment.lut.ddl.size(), 1024u);
    EXPECT_TRUE(out.assessment.measured.pass);
    EXPECT_LT(out.assessment.measured.maxDeviationPercent, 1e-6);
    EXPECT_EQ(out.profile.name(), "room-3");
    ASSERT_TRUE(out.profile.spec().calibration);
    EXPECT_EQ(out.profile.spec().calibration->display_class, "secondary");
    EXPECT_EQ(out.record.readings.size(), 18u);
    EXPECT_EQ(out.record.displayClass, DisplayClass::Secondary);
    EXPECT_FALSE(out.record.serial);
    // The CLI's assessment of the same readings is the same numbers.
    const auto cli = assessGsdfCalibration(CharacteristicCurve(s.measurements()), {0.2}, DisplayClass::Secondary, 10);
    EXPECT_EQ(cli.lut.ddl, out.assessment.lut.ddl);
    EXPECT_DOUBLE_EQ(cli.predicted.maxDeviationPercent, out.assessment.predicted.maxDeviationPercent);
}

// ---------------------------------------------------------------------------------------------------
// Report and QA history as JSON

TEST(CalibrationJson, ReportAndAppendedHistory) {
    const auto pts = sample([](double d) { return 0.5 + 299.5 * std::pow(d / 255, 2.2); }, 255);
    const auto r = assessConformance(pts, 255, {0.1}, DisplayClass::Primary);
    const auto j = nlohmann::json::parse(conformanceReportToJson(r, &r));
    EXPECT_EQ(j["pass"], false);
    EXPECT_DOUBLE_EQ(j["max_deviation_percent"].get<double>(), r.maxDeviationPercent);
    EXPECT_DOUBLE_EQ(j["luminance_ratio"].get<double>(), r.luminanceRatio);
    EXPECT_EQ(j["jnd_steps"], r.jndSteps);
    EXPECT_EQ(j["steps"].size(), 17u);
    EXPECT_TRUE(j.contains("calibrated_prediction"));
    EXPECT_TRUE(j["rules"].contains("ambient"));

    const fs::path history = scratch("qa/history.jsonl");
    fs::remove(history);
    std::vector<Reading> readings;
    for (const auto& p : pts) readings.push_back({int(p.ddl), {p.cd_m2}, 0});
    SessionRecord rec{"2026-12-12T10:00:00Z", "room-2", std::string("SN 7"), "m.csv", {0.1}, readings, r, 3.2, {}, {}, "p.json", {}, {}};
    appendSessionRecord(history, rec);
    rec.serial.reset();
    rec.date = "2026-12-13T10:00:00Z";
    appendSessionRecord(history, rec);
    std::ifstream in(history);
    std::vector<nlohmann::json> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0]["serial"], "SN 7");
    EXPECT_TRUE(lines[1]["serial"].is_null());
    EXPECT_EQ(lines[1]["date"], "2026-12-13T10:00:00Z");
    EXPECT_EQ(lines[0]["readings"].size(), 18u);
    EXPECT_EQ(lines[0]["readings"][1][0], 15);
    EXPECT_EQ(lines[0]["result"]["pass"], false);
    EXPECT_EQ(lines[0]["result"]["gsdf"]["pass"], false);
    EXPECT_DOUBLE_EQ(lines[0]["result"]["gsdf"]["predicted_max_deviation_percent"].get<double>(), 3.2);
    EXPECT_EQ(lines[0]["profile"], "p.json");
    EXPECT_THROW(appendSessionRecord("/proc/hdrvr-no/history.jsonl", rec), Error);
}

TEST(CalibrationJson, HistoryReadsBackAndNamesDamagedLines) {
    const fs::path history = scratch("qa/read_back.jsonl");
    fs::remove(history);
    EXPECT_TRUE(readSessionHistory(history).entries.empty());  // no file yet: empty history
    const auto pts = sample([](double d) { return 0.5 + 299.5 * std::pow(d / 255, 2.2); }, 255);
    const auto r = assessConformance(pts, 255, {0.1}, DisplayClass::Primary);
    std::vector<Reading> readings;
    for (const auto& p : pts) readings.push_back({int(p.ddl), {p.cd_m2}, 0});
    SessionRecord rec{"2026-12-12T10:00:00Z", "room-2", std::string("SN 7"), "", {0.1}, readings, r, 3.2, {}, {},
                      "/x/room-2.json", DisplayClass::Primary, "hdrvr-viewer 1.2"};
    appendSessionRecord(history, rec);
    { std::ofstream(history, std::ios::app) << "{not json\n\n{\"display\":3}\n"; }
    rec.displayName = "room-9";
    rec.serial.reset();
    rec.displayClass.reset();
    appendSessionRecord(history, rec);
    const auto h = readSessionHistory(history);
    ASSERT_EQ(h.entries.size(), 2u);
    ASSERT_EQ(h.problems.size(), 2u);
    EXPECT_NE(h.problems[0].find("line 2: not a JSON object"), std::string::npos) << h.problems[0];
    EXPECT_NE(h.problems[1].find("line 4: no \"date\""), std::string::npos) << h.problems[1];
    const auto& a = h.entries[0];
    EXPECT_EQ(a.line, 1);
    EXPECT_EQ(a.displayName, "room-2");
    EXPECT_EQ(a.serial, "SN 7");
    EXPECT_EQ(a.displayClass, "primary");
    EXPECT_EQ(a.pass, false);
    EXPECT_DOUBLE_EQ(*a.maxDeviationPercent, r.maxDeviationPercent);
    ASSERT_EQ(a.readings.size(), 18u);
    EXPECT_EQ(a.readings[1].ddl, 15);
    EXPECT_DOUBLE_EQ(a.readings[1].emitted.cd_m2, pts[1].cd_m2);
    EXPECT_EQ(a.profile, "/x/room-2.json");
    EXPECT_EQ(a.software, "hdrvr-viewer 1.2");
    EXPECT_EQ(h.entries[1].line, 5);
    EXPECT_FALSE(h.entries[1].serial);
    EXPECT_EQ(h.entries[1].displayClass, "primary");  // from result.gsdf.class when the record has none
}
