// SeriesScanner on the shared data (MANIFEST.md): what is found, how series are split, what is skipped.
#include "dicom/series_scanner.h"
#include "core/error.h"
#include "support/dicom_files.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace hdrvr::dicom {
namespace {

using test::readJson;
using test::sharedData;

std::vector<const SeriesInfo*> ofKind(const ScanReport& r, const std::string& kind) {
    std::vector<const SeriesInfo*> v;
    for (const auto& s : r.series)
        if (s.kind == kind) v.push_back(&s);
    return v;
}

void expectSpacing(const SeriesInfo& s, const nlohmann::json& digest) {
    const double tol = 0.001;  // mm, the tolerance against dcm2niix
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(s.dims[a], digest["dim"][a].get<int>()) << "axis " << a;
        EXPECT_NEAR(s.spacing_mm[a], digest["pixdim"][a].get<double>(), tol) << "axis " << a;
    }
}

TEST(SeriesScanner, MixedFolderHasOneCtStackPlusLocalizerAndScreenshots) {
    const auto r = scanSeries(sharedData() + "/ct_head_philips_mixed_series/dicom");
    EXPECT_EQ(r.filesSeen, 35);
    EXPECT_EQ(r.skippedFiles, 0);
    const auto volumes = ofKind(r, "volume");
    ASSERT_EQ(volumes.size(), 1u) << "only series 201 is a CT volume";
    const SeriesInfo& s = *volumes.front();
    EXPECT_EQ(s.number, 201);
    EXPECT_EQ(s.description, "STD BRAIN 5MM");
    EXPECT_EQ(s.modality, "CT");
    EXPECT_EQ(s.slices, 28);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    expectSpacing(s, readJson(sharedData() + "/ct_head_philips_mixed_series/ref/1A_TRAUMA_PLAIN_HEAD_DM_Head_201.nii.digest.json"));
    const auto loc = ofKind(r, "localizer");
    ASSERT_EQ(loc.size(), 1u);
    EXPECT_EQ(loc.front()->number, 100);
    EXPECT_EQ(loc.front()->dims[1], 256);
    int screenshots = 0;
    for (const auto* sc : ofKind(r, "secondary_capture")) {
        EXPECT_EQ(sc->description, "Exam Summary");
        screenshots += sc->slices;
    }
    EXPECT_EQ(screenshots, 6);
    // Nothing stacked the screenshots with the CT slices.
    for (const auto& other : r.series)
        if (&other != &s) {
            EXPECT_NE(other.uid, s.uid);
        }
}

TEST(SeriesScanner, GeTiltVariableSpacingMeasuredFromPositions) {
    const auto r = scanSeries(sharedData() + "/ct_head_ge_tilt_varspacing/dicom");
    ASSERT_EQ(r.series.size(), 1u);
    const auto& s = r.series.front();
    // dcm2niix's uncorrected stack: 512×512×28 at the first gap along the normal, 4.0019 mm.
    expectSpacing(s, readJson(sharedData() + "/ct_head_ge_tilt_varspacing/ref/_2.nii.digest.json"));
    EXPECT_TRUE(s.geometry.tilted);
    EXPECT_NEAR(s.geometry.tiltDeg, 18.5, 0.01);  // GantryDetectorTilt says +18.5
    EXPECT_FALSE(s.geometry.uniform);
    const bool mentionsGap = std::any_of(s.warnings.begin(), s.warnings.end(),
                                         [](const std::string& w) { return w.find("gap 1.08 mm between slices 14 and 15") != std::string::npos; });
    EXPECT_TRUE(mentionsGap) << "the 1.14 mm table step (1.08 mm on the normal) is reported with its slices";
    // Sorted by position, not by file name or InstanceNumber.
    for (size_t k = 1; k < s.geometry.along.size(); ++k) EXPECT_GT(s.geometry.along[k], s.geometry.along[k - 1]);
}

TEST(SeriesScanner, PhilipsTiltStackDimsAndSpacing) {
    const auto r = scanSeries(sharedData() + "/ct_phantom_philips_tilt/dicom");
    ASSERT_EQ(r.series.size(), 1u);
    const auto& s = r.series.front();
    expectSpacing(s, readJson(sharedData() + "/ct_phantom_philips_tilt/ref/1F_STEREOTAXIS_Head_201.nii.digest.json"));
    EXPECT_NEAR(s.geometry.tiltDeg, 18.5, 0.01);
    EXPECT_TRUE(s.geometry.uniform);
}

TEST(SeriesScanner, CompressedFoldersListTheirTransferSyntax) {
    for (const char* folder : {"jpeg_lossless_sv1_1.2.840.10008.1.2.4.70", "jpegls_lossless_1.2.840.10008.1.2.4.80",
                               "rle_lossless_1.2.840.10008.1.2.5", "jpeg_extended_12bit_lossy_1.2.840.10008.1.2.4.51"}) {
        SCOPED_TRACE(folder);
        const auto r = scanSeries(sharedData() + "/ct_head_philips_compressed_derived/" + folder);
        ASSERT_EQ(r.series.size(), 1u);
        const auto& s = r.series.front();
        EXPECT_EQ(s.slices, 28);
        const std::string f(folder);
        ASSERT_EQ(s.transferSyntaxes.size(), 1u);
        EXPECT_EQ(s.transferSyntaxes.front(), f.substr(f.rfind('_') + 1));
        EXPECT_NEAR(s.spacing_mm[2], 5.0, 0.001);
    }
}

TEST(SeriesScanner, SameSopInstanceUidIsADuplicateNotASlice) {
    // Ten encodings of one 2-frame Enhanced CT object: the 8 lossless ones keep its SOP Instance
    // UID (7 duplicates dropped); the 2 lossy transcodes got new UIDs, so they are distinct
    // instances at the same positions and become their own stacks, never 4- or 20-frame stacks.
    const auto r = scanSeries(sharedData() + "/ct_codec_single_and_multiframe/CT0012_enhanced_ct_2frames");
    EXPECT_EQ(r.duplicateInstances, 7);
    ASSERT_EQ(r.series.size(), 3u);
    for (const auto& s : r.series) {
        EXPECT_EQ(s.slices, 2);
        EXPECT_NE(s.splitReason.find("repeated positions"), std::string::npos) << s.splitReason;
    }
    const auto& w = r.series.front().warnings;
    EXPECT_TRUE(std::any_of(w.begin(), w.end(), [](const std::string& s) { return s.find("7 duplicate") != std::string::npos; }));
}

TEST(SeriesScanner, EnhancedCtFramesGetPerFrameGeometry) {
    const auto r = scanSeries(sharedData() + "/ct_codec_single_and_multiframe/CT0012_enhanced_ct_2frames/CT0012.explicit_little_endian.dcm");
    ASSERT_EQ(r.series.size(), 1u);
    const auto& s = r.series.front();
    EXPECT_EQ(s.slices, 2);
    EXPECT_TRUE(s.geometry.hasGeometry);
    EXPECT_NEAR(s.spacing_mm[0], 0.389, 0.001);
    EXPECT_NEAR(s.spacing_mm[2], 10.0, 0.001);  // manifest: 2 frames 10 mm apart
    EXPECT_DOUBLE_EQ(s.frames[0].rescaleIntercept, -1024);
}

TEST(SeriesScanner, BrokenAndNonDicomFilesAreCountedNotFatal) {
    const auto r = scanSeries(sharedData() + "/pydicom_transfer_syntax_singles");
    EXPECT_EQ(r.filesSeen, 21);
    const auto reason = [&](const std::string& name) -> std::string {
        for (const auto& s : r.skipped)
            if (s.path.size() >= name.size() && s.path.compare(s.path.size() - name.size(), name.size(), name) == 0) return s.reason;
        return "";
    };
    EXPECT_NE(reason("README.txt").find("not DICOM"), std::string::npos) << reason("README.txt");
    EXPECT_NE(reason("MR_truncated.dcm"), "") << "the truncated file is skipped with a reason";
    EXPECT_NE(reason("ExplVR_LitEndNoMeta.dcm").find("without pixel data"), std::string::npos);
    EXPECT_EQ(r.skippedFiles, static_cast<int>(r.skipped.size()));
    // CT_small is still found next to the broken files.
    EXPECT_TRUE(std::any_of(r.series.begin(), r.series.end(), [](const SeriesInfo& s) { return s.dims[0] == 128 && s.modality == "CT"; }));
}

TEST(SeriesScanner, ProgressReachesOneAndCancelThrows) {
    double last = 0;
    int calls = 0;
    scanSeries(sharedData() + "/ct_head_philips_mixed_series/dicom", [&](double f, std::string_view stage) {
        EXPECT_EQ(stage, "scan");
        EXPECT_GE(f, last);
        last = f;
        ++calls;
        return true;
    });
    EXPECT_GE(calls, 1);
    EXPECT_DOUBLE_EQ(last, 1.0);
    EXPECT_THROW(scanSeries(sharedData() + "/ct_head_philips_mixed_series/dicom", [](double, std::string_view) { return false; }),
                 Cancelled);
}

TEST(SeriesScanner, MissingPathIsAnInputError) {
    try {
        scanSeries("/nonexistent/hdrvr/folder");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/hdrvr/folder"), std::string::npos);
    }
}

TEST(SeriesScanner, SelectByIndexUidAndStack) {
    const auto r = scanSeries(sharedData() + "/ct_head_philips_mixed_series/dicom");
    const auto& byIndex = selectSeries(r, "1");
    EXPECT_EQ(&selectSeries(r, byIndex.uid), &byIndex);
    try {
        selectSeries(r, "1.2.3.nope");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(byIndex.uid), std::string::npos) << "lists the valid choices";
    }
}

}  // namespace
}  // namespace hdrvr::dicom
