// `hdrvr slices` end to end: a phantom series written for the purpose (rows flipped and stacked
// superior → inferior, the patient's left marked), raw data, and the errors.
#include "dicom/head_phantom.h"
#include "support/run_cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using hdrvr::test::freshTempDir;
using hdrvr::test::runHdrvr;

namespace {

nlohmann::json readJson(const fs::path& f) {
    std::ifstream in(f);
    return nlohmann::json::parse(in);
}

TEST(SlicesCli, FlippedSeriesGetsRadiologicalLabelsAndPatientCentres) {
    const fs::path dir = freshTempDir("slices_cli");
    hdrvr::dicom::HeadPhantomSpec spec;
    spec.columns = spec.rows = 64, spec.slices = 32;
    spec.pixel_mm = 3, spec.slice_mm = 5;
    spec.orientation = {-1, 0, 0, 0, 1, 0};  // rows flipped: k then runs superior → inferior
    spec.left_marker = true;
    hdrvr::dicom::writeHeadPhantom(dir / "dicom", spec);
    const auto s = runHdrvr("slices " + (dir / "dicom").string() + " --at 40,0,30 --window 2000 --level 500 --out " +
                            (dir / "out").string() + " --json");
    ASSERT_EQ(s.code, 0) << s.err;
    const auto report = nlohmann::json::parse(s.out);
    EXPECT_EQ(report, readJson(dir / "out" / "report.json"));
    for (const char* f : {"axial.png", "coronal.png", "sagittal.png"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
    const auto& v = report["views"];
    auto labels = [&](const char* view) {
        const auto& l = v[view]["labels"];
        return l["top"].get<std::string>() + l["bottom"].get<std::string>() + l["left"].get<std::string>() +
               l["right"].get<std::string>();
    };
    EXPECT_EQ(labels("axial"), "APRL");
    EXPECT_EQ(labels("coronal"), "SIRL");
    EXPECT_EQ(labels("sagittal"), "SIAP");
    EXPECT_EQ(report["window"]["unit"], "HU");
    EXPECT_EQ(report["window"]["window"], 2000);
    EXPECT_EQ(report["convention"], "radiological");
    EXPECT_TRUE(report["warnings"].is_array());
    EXPECT_EQ(report["input"].get<std::string>().find(dir.string()), std::string::npos) << "the path is withheld";
    // Finest spacing 3 mm; each plane through the point along its normal, centred on the volume.
    EXPECT_DOUBLE_EQ(v["axial"]["pixel_spacing_mm"].get<double>(), 3.0);
    EXPECT_NEAR(v["axial"]["centre_lps_mm"][2].get<double>(), 30, 1e-3);
    EXPECT_NEAR(v["coronal"]["centre_lps_mm"][1].get<double>(), 0, 1e-3);
    EXPECT_NEAR(v["sagittal"]["centre_lps_mm"][0].get<double>(), 40, 1e-3);
    EXPECT_NEAR(v["axial"]["centre_lps_mm"][0].get<double>(), 0, 1e-3);
    // Image +x is the patient's left (radiological), whatever the stored rows do.
    EXPECT_EQ(v["axial"]["right_lps"], nlohmann::json::array({1.0, 0.0, 0.0}));

    const auto n = runHdrvr("slices " + (dir / "dicom").string() + " --neurological --size 100 --out " +
                            (dir / "neuro").string() + " --json");
    ASSERT_EQ(n.code, 0) << n.err;
    const auto nr = nlohmann::json::parse(n.out);
    EXPECT_EQ(nr["views"]["axial"]["labels"]["left"], "L");
    EXPECT_EQ(nr["views"]["axial"]["image_px"][0], 100);  // --size: the longer side
    fs::remove_all(dir);
}

TEST(SlicesCli, RawDataIsInStoredUnitsNotHu) {
    const fs::path dir = freshTempDir("slices_raw");
    {
        std::ofstream f(dir / "cube.raw", std::ios::binary);
        for (int i = 0; i < 8 * 8 * 8; ++i) f.put(char(i % 200));
    }
    const auto r = runHdrvr("slices --raw " + (dir / "cube.raw").string() + ":8x8x8:uint8 --out " + (dir / "out").string() +
                            " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto report = nlohmann::json::parse(r.out);
    EXPECT_EQ(report["window"]["unit"], "stored units");
    EXPECT_GT(report["window"]["window"].get<double>(), 1);
    fs::remove_all(dir);
}

TEST(SlicesCli, BadPointIsABadInput) {
    const auto r = runHdrvr("slices --at 1,2 --out /tmp/never");
    EXPECT_EQ(r.code, 3);
    EXPECT_NE(r.err.find("--at '1,2'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("X,Y,Z"), std::string::npos) << r.err;
}

}  // namespace
