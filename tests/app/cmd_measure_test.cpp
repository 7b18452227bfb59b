// `hdrvr measure` end to end on a head phantom series written for the purpose: ROI statistics over
// regions whose HU the phantom's specification fixes (white matter 28 HU; the left lateral ventricle,
// CSF 5 HU, an ellipse of semi-axes 7 mm (L–R) × 32 mm (A–P) centred at (−11, 5) mm in the plane
// z = 15 mm), the distance between two points and the value at a point; stored units for raw data; and
// the errors.
#include "dicom/head_phantom.h"
#include "support/phantom_regions.h"
#include "support/run_cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace fs = std::filesystem;
using hdrvr::test::freshTempDir;
using hdrvr::test::runHdrvr;

namespace {

constexpr double kWhite = hdrvr::test::kWhiteMatterHu, kCsf = hdrvr::test::kCsfHu;

// The ventricle's cross-section in its central plane z = 15 mm: 7 × 32 mm.
double ventricleFraction(double r) {
    return hdrvr::test::ellipseFractionOfDisc(r, hdrvr::test::kVentricleA, hdrvr::test::kVentricleB);
}

class MeasureCli : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new fs::path(freshTempDir("measure_cli"));
        hdrvr::dicom::HeadPhantomSpec spec;
        spec.columns = spec.rows = 128, spec.pixel_mm = 1.5;  // anisotropic: 1.5 × 1.5 × 2.5 mm
        spec.slices = 48, spec.slice_mm = 2.5;
        hdrvr::dicom::writeHeadPhantom(*dir_ / "dicom", spec);
    }
    static void TearDownTestSuite() {
        fs::remove_all(*dir_);
        delete dir_;
    }
    static nlohmann::json measure(const std::string& args) {
        const auto r = runHdrvr("measure " + (*dir_ / "dicom").string() + " " + args + " --json");
        EXPECT_EQ(r.code, 0) << args << ": " << r.err;
        return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
    }
    static fs::path* dir_;
};
fs::path* MeasureCli::dir_ = nullptr;

TEST_F(MeasureCli, UniformWhiteMatterAndTheDistance) {
    // (0, 40, 40) ± 12 mm lies inside the white-matter ellipsoid (centre (0, 2, 8), semi-axes 52, 70,
    // 78) and clear of the ventricles (z 3…27) in both planes.
    const auto j = measure("--roi 0,40,40:12 --distance 1,2,3:4,6,15");
    ASSERT_TRUE(j.contains("roi"));
    EXPECT_EQ(j.size(), 2u) << j.dump();
    const auto& roi = j["roi"];
    EXPECT_EQ(roi.size(), 7u) << roi.dump();
    EXPECT_EQ(roi["plane"], "axial");
    EXPECT_EQ(roi["unit"], "HU");
    // Whole HU in the files and a uniform region: every interpolated sample is 28.
    EXPECT_NEAR(roi["mean"].get<double>(), kWhite, 1e-3);
    EXPECT_NEAR(roi["sd"].get<double>(), 0, 1e-3);
    EXPECT_NEAR(roi["min"].get<double>(), kWhite, 1e-3);
    EXPECT_NEAR(roi["max"].get<double>(), kWhite, 1e-3);
    EXPECT_NEAR(roi["area_mm2"].get<double>(), std::numbers::pi * 144, 1e-3);
    EXPECT_NEAR(j["distance_mm"].get<double>(), 13, 1e-4);  // √(3² + 4² + 12²)

    const auto c = measure("--roi 0,40,40:12:coronal");
    EXPECT_EQ(c["roi"]["plane"], "coronal");
    EXPECT_NEAR(c["roi"]["mean"].get<double>(), kWhite, 1e-3);
    EXPECT_FALSE(c.contains("distance_mm"));
}

TEST_F(MeasureCli, RoiAcrossTheVentricleHasTheMixtureMeanAndSd) {
    const double r = 10, p = ventricleFraction(r);
    ASSERT_GT(p, 0.5);
    ASSERT_LT(p, 0.9);
    // Two values a (fraction p) and b: mean b + p(a − b), SD |a − b|·√(p(1 − p)).
    const double mean = kWhite + p * (kCsf - kWhite), sd = (kWhite - kCsf) * std::sqrt(p * (1 - p));
    const auto j = measure("--roi -11,5,15:10");
    const auto& roi = j["roi"];
    // Tolerances: the voxels straddling the ventricle's wall hold partial-volume means (1.5 mm
    // pixels), interpolated again between voxels. That blur keeps the mean within 0.5 HU and can only
    // pull samples towards it: the SD lies between 80 % and 100 % of the sharp-edged mixture's.
    EXPECT_NEAR(roi["mean"].get<double>(), mean, 0.5) << "p " << p;
    EXPECT_LE(roi["sd"].get<double>(), 1.01 * sd) << "p " << p;
    EXPECT_GE(roi["sd"].get<double>(), 0.8 * sd) << "p " << p;
    EXPECT_NEAR(roi["min"].get<double>(), kCsf, 0.5);
    EXPECT_NEAR(roi["max"].get<double>(), kWhite, 0.5);
    EXPECT_NEAR(roi["area_mm2"].get<double>(), std::numbers::pi * r * r, 1e-3);
}

TEST_F(MeasureCli, ValueAtAPointAndTextOutput) {
    const auto j = measure("--at 0,40,40");
    EXPECT_NEAR(j["value"]["value"].get<double>(), kWhite, 1e-3);
    EXPECT_EQ(j["value"]["unit"], "HU");
    const auto t = runHdrvr("measure " + (*dir_ / "dicom").string() + " --roi 0,40,40:12 --distance 0,0,0:30,40,0");
    ASSERT_EQ(t.code, 0) << t.err;
    EXPECT_NE(t.out.find("mean 28.0 HU"), std::string::npos) << t.out;
    EXPECT_NE(t.out.find("distance 50.00 mm"), std::string::npos) << t.out;
}

TEST_F(MeasureCli, BadValuesNameTheOptionValueAndForm) {
    const std::string in = (*dir_ / "dicom").string();
    struct Bad {
        std::string args, want;
    };
    for (const Bad& b : {Bad{"--roi 0,0,0", "--roi '0,0,0': no radius"},
                         Bad{"--roi 0,0,0:-2", "radius -2 mm is not positive"},
                         Bad{"--roi 0,0,0:abc", "radius 'abc' is not a number"},
                         Bad{"--roi 0,0,0:5:oblique", "plane 'oblique' is not axial, coronal or sagittal"},
                         Bad{"--roi 0,0:5", "--roi centre '0,0' is not X,Y,Z"},
                         Bad{"--distance 1,2:3,4,5", "--distance start '1,2' is not X,Y,Z"},
                         Bad{"--distance 1,2,3", "--distance '1,2,3' is not X1,Y1,Z1:X2,Y2,Z2"},
                         Bad{"--roi 500,0,0:5", "outside the volume"},
                         Bad{"--at 0,0,900", "--at '0,0,900': the point lies outside the volume"}}) {
        const auto r = runHdrvr("measure " + in + " " + b.args);
        EXPECT_EQ(r.code, 3) << b.args << ": " << r.err;
        EXPECT_NE(r.err.find(b.want), std::string::npos) << b.args << ": " << r.err;
    }
    const auto r = runHdrvr("measure " + in);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("nothing to measure"), std::string::npos) << r.err;
}

TEST(MeasureCliRaw, StoredUnitsAreNotHu) {
    const fs::path dir = freshTempDir("measure_raw");
    {
        std::ofstream f(dir / "cube.raw", std::ios::binary);
        for (int i = 0; i < 8 * 8 * 8; ++i) f.put(char(7));
    }
    const auto r = runHdrvr("measure --raw " + (dir / "cube.raw").string() + ":8x8x8:uint8 --roi 3.5,3.5,3.5:2 --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["roi"]["unit"], "stored units");
    EXPECT_NEAR(j["roi"]["mean"].get<double>(), 7, 1e-6);
    fs::remove_all(dir);
}

}  // namespace
