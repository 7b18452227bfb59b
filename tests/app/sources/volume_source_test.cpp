// The one volume resolver of the CLI and the viewer, on real files: a NRRD written here, phantom
// DICOM series (src/dicom's writer), a raw file, the Stanford CT head from ../shared/data.
#include "app/sources/volume_source.h"

#include "support/dicom_files.h"
#include "dicom/head_phantom.h"
#include "core/error.h"
#include "render/io/nrrd.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace hdrvr;
using namespace hdrvr::sources;
using hdrvr::test::TempDir;
namespace fs = std::filesystem;

namespace {

// Expects `f` to throw E with `part` in its message.
template <typename E, typename F>
void expectThrowWith(F&& f, const std::string& part) {
    try {
        f();
        ADD_FAILURE() << "no exception; expected one saying '" << part << "'";
    } catch (const E& e) {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
}

dicom::HeadPhantomSpec smallPhantom(int n, int slices) {
    dicom::HeadPhantomSpec spec;
    spec.columns = spec.rows = n;
    spec.slices = slices;
    spec.pixel_mm = 200.0 / n;
    spec.slice_mm = 160.0 / slices;
    return spec;
}

TEST(VolumeSource, ANrrdIsOneVolumeReadAsWritten) {
    TempDir t("hdrvr-sources-test");
    Volume v;
    v.dims = {5, 4, 3};
    v.spacing_mm = {0.5, 0.75, 2.0};
    v.origin_mm = {-10, 20, 30};
    v.hu.resize(v.voxelCount());
    for (size_t i = 0; i < v.hu.size(); ++i) v.hu[i] = float(i) * 1.5f - 7;
    const fs::path file = t.path / "v.nrrd";
    writeNrrd(file, v);

    const SourceScan scan = scanSource(file);
    ASSERT_EQ(scan.series.size(), 1u);
    EXPECT_EQ(scan.series[0].kind, "volume");
    EXPECT_EQ(scan.series[0].label, "v.nrrd");
    EXPECT_EQ(scan.series[0].dims, v.dims);
    EXPECT_EQ(chooseCandidate(scan), 0);
    const LoadedVolume loaded = loadCandidate(scan, 0);
    ASSERT_TRUE(loaded.volume);
    EXPECT_EQ(loaded.volume->dims, v.dims);
    EXPECT_EQ(loaded.volume->hu, v.hu);
    EXPECT_EQ(loaded.volume->spacing_mm, v.spacing_mm);
    EXPECT_EQ(loaded.source, file.string());
    // The command line's call reads the same voxels.
    EXPECT_EQ(resolveVolume(file.string(), "").volume->hu, v.hu);
}

TEST(VolumeSource, ADicomFolderListsEverySeriesAndLoadsTheLargestByDefault) {
    TempDir t("hdrvr-sources-test");
    dicom::writeHeadPhantom(t.path / "small", smallPhantom(32, 8));
    dicom::writeHeadPhantom(t.path / "large", smallPhantom(48, 12));
    const SourceScan scan = scanSource(t.path);
    ASSERT_EQ(scan.series.size(), 2u);
    EXPECT_EQ(scan.filesSeen, 20);
    for (const auto& c : scan.series) {
        EXPECT_EQ(c.kind, "volume");
        EXPECT_EQ(c.modality, "CT");
        EXPECT_EQ(c.label.rfind("series ", 0), 0u) << c.label;
    }
    // dicom::defaultSeries: the most voxels.
    const int pick = chooseCandidate(scan);
    EXPECT_EQ(scan.series[size_t(pick)].dims, (std::array<int, 3>{48, 48, 12}));
    const LoadedVolume loaded = loadCandidate(scan, pick);
    EXPECT_EQ(loaded.volume->dims, (std::array<int, 3>{48, 48, 12}));
    EXPECT_TRUE(loaded.volume->values_hu);
    EXPECT_NE(loaded.source.find(" (series "), std::string::npos) << loaded.source;
    // An index names the other one.
    const int other = chooseCandidate(scan, std::to_string(1 - pick));
    EXPECT_EQ(loadCandidate(scan, other).volume->dims, (std::array<int, 3>{32, 32, 8}));
    expectThrowWith<InputError>([&] { chooseCandidate(scan, "7"); }, "7");
    expectThrowWith<InputError>([&] { loadCandidate(scan, 2); }, "series index 2");
}

// A saved scene's study: read again by its path and series selector, its UIDs checked; a path that is
// gone, or that now holds another study, is named with the UIDs.
TEST(VolumeSource, AStudyIsReadAgainByPathAndUidsAndAMissingOneIsNamed) {
    TempDir t("hdrvr-sources-test");
    dicom::writeHeadPhantom(t.path / "small", smallPhantom(32, 8));
    dicom::writeHeadPhantom(t.path / "large", smallPhantom(48, 12));
    const SourceScan scan = scanSource(t.path);
    const LoadedVolume first = loadCandidate(scan, chooseCandidate(scan, "1"));
    EXPECT_EQ(first.input, t.path.string());
    ASSERT_FALSE(first.seriesUid.empty());
    ASSERT_FALSE(first.studyUid.empty());
    EXPECT_EQ(first.selector, first.seriesUid);
    EXPECT_NE(first.studyUid, first.seriesUid) << "the Study Instance UID, not the series' again";
    const LoadedVolume again = loadStudy(first.input, first.selector, first.seriesUid, first.studyUid, "s.hdrvr.json");
    EXPECT_EQ(again.volume->dims, first.volume->dims);
    EXPECT_EQ(again.volume->hu, first.volume->hu);
    EXPECT_EQ(loadStudy("", "", "", "", "s.hdrvr.json").source, "built-in phantom");
    // Gone: the scene file, the path and both UIDs in the message.
    const std::string gone = (t.path / "moved").string();
    for (const std::string& part : {std::string("s.hdrvr.json"), gone, first.seriesUid, first.studyUid, std::string("does not exist")})
        expectThrowWith<InputError>([&] { loadStudy(gone, first.selector, first.seriesUid, first.studyUid, "s.hdrvr.json"); }, part);
    // Another study at the same path: refused, not shown as the scene's.
    expectThrowWith<InputError>([&] { loadStudy(first.input, first.selector, first.seriesUid, "1.2.3.999", "s.hdrvr.json"); },
                                "not the scene's study");
    expectThrowWith<InputError>([&] { loadStudy(first.input, "1.2.3.4.5", "1.2.3.4.5", "", "s.hdrvr.json"); }, "1.2.3.4.5");
}

TEST(VolumeSource, TheReportSourceWithholdsAPathUnlessAsked) {
    TempDir t("hdrvr-sources-test");
    const fs::path dir = t.path / "DOE^JANE";
    dicom::writeHeadPhantom(dir, smallPhantom(16, 4));
    const LoadedVolume loaded = resolveVolume(dir.string(), "");
    const std::string withheld = reportSource(loaded, false);
    EXPECT_EQ(withheld.find("DOE"), std::string::npos) << withheld;
    EXPECT_EQ(withheld.rfind("input #", 0), 0u) << withheld;
    EXPECT_EQ(reportSource(loaded, true), loaded.source);
    EXPECT_NE(loaded.source.find("DOE^JANE"), std::string::npos);
}

TEST(VolumeSource, ARawSpecIsReadOnlyWhenLoaded) {
    TempDir t("hdrvr-sources-test");
    const fs::path file = t.path / "cube.raw";
    std::ofstream(file, std::ios::binary) << std::string(8 * 8 * 8, '\x07');
    const std::string spec = file.string() + ":8x8x8:uint8:1x1x2";
    const SourceScan scan = scanSource(spec);
    ASSERT_EQ(scan.series.size(), 1u);
    EXPECT_EQ(scan.series[0].kind, "raw");
    EXPECT_EQ(scan.series[0].spacing_mm, (std::array<double, 3>{1, 1, 2}));
    fs::resize_file(file, 100);  // truncated after the scan: the load reads it and says so
    expectThrowWith<InputError>([&] { loadCandidate(scan, 0); }, "cube.raw");
    std::ofstream(file, std::ios::binary) << std::string(8 * 8 * 8, '\x07');
    const LoadedVolume loaded = resolveVolume("", spec);
    EXPECT_EQ(loaded.volume->hu.front(), 7.f);
    EXPECT_EQ(loaded.source, "raw:" + spec);
    EXPECT_EQ(reportSource(loaded, false).rfind("raw volume #", 0), 0u);
}

TEST(VolumeSource, WhatHoldsNoVolumeIsBadInputNamingIt) {
    TempDir t("hdrvr-sources-test");
    expectThrowWith<InputError>([&] { scanSource(t.path / "missing"); }, "missing' does not exist");
    std::ofstream(t.path / "notes.txt") << "not DICOM";
    const SourceScan scan = scanSource(t.path);
    EXPECT_TRUE(scan.series.empty());
    EXPECT_EQ(scan.skippedFiles, 1);
    expectThrowWith<InputError>([&] { chooseCandidate(scan); }, "holds no DICOM series");
    expectThrowWith<InputError>([&] { resolveVolume(t.path.string(), ""); }, "--raw FILE:WxHxD:TYPE");
}

TEST(VolumeSource, TheBuiltInPhantomIsTheDefault) {
    const LoadedVolume loaded = resolveVolume("", "");
    const dicom::HeadPhantomSpec spec;
    EXPECT_EQ(loaded.volume->dims, (std::array<int, 3>{spec.columns, spec.rows, spec.slices}));
    EXPECT_EQ(loaded.source, "built-in phantom");
    EXPECT_EQ(reportSource(loaded, false), "built-in phantom");
}

TEST(VolumeSource, TheStanfordCtHeadFolder) {
    const fs::path dir = fs::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead";
    if (!fs::exists(dir)) GTEST_SKIP() << "shared data not found at " << dir;
    const SourceScan scan = scanSource(dir);
    ASSERT_EQ(scan.series.size(), 1u);
    EXPECT_EQ(scan.series[0].kind, "raw");
    EXPECT_EQ(scan.series[0].dims, (std::array<int, 3>{256, 256, 113}));
    int reports = 0;
    const LoadedVolume loaded = loadCandidate(scan, 0, [&](double, std::string_view) { return ++reports > 0; });
    EXPECT_EQ(loaded.volume->dims, (std::array<int, 3>{256, 256, 113}));
    EXPECT_GT(reports, 0);
    EXPECT_THROW(loadCandidate(scan, 0, [](double, std::string_view) { return false; }), Cancelled);
}

}  // namespace
