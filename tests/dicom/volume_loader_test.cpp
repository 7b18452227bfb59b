// VolumeLoader on the shared data: voxels against dcm2niix's references (exact where lossless),
// per-file rescale, compressed variants, tilt correction within a stated tolerance.
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "support/dicom_files.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace hdrvr::dicom {
namespace {

using test::readJson;
using test::sharedData;

SeriesInfo onlyVolume(const std::string& folder) {
    auto r = scanSeries(folder);
    for (auto& s : r.series)
        if (s.kind == "volume") return s;
    ADD_FAILURE() << "no volume in " << folder;
    return {};
}

LoadedVolume load(const std::string& folder, LoadOptions o = {}) { return loadSeries(onlyVolume(folder), o); }

const std::string kMixed = "/ct_head_philips_mixed_series/dicom";
const std::string kCompressed = "/ct_head_philips_compressed_derived/";

// NIfTI voxel (0,0,0) is our (0, rows−1, 0): dcm2niix flips rows. Its qform offset is in RAS.
void expectNiftiOrigin(const Volume& v, const nlohmann::json& digest) {
    std::array<double, 3> p{};
    for (int a = 0; a < 3; ++a) p[a] = v.origin_mm[a] + (v.dims[1] - 1) * v.spacing_mm[1] * v.axis[1][a];
    EXPECT_NEAR(-p[0], digest["qform"][0][3].get<double>(), 0.01);
    EXPECT_NEAR(-p[1], digest["qform"][1][3].get<double>(), 0.01);
    EXPECT_NEAR(p[2], digest["qform"][2][3].get<double>(), 0.01);
}

TEST(VolumeLoader, MixedSeriesStackEqualsDcm2niixExactly) {
    const auto lv = load(sharedData() + kMixed);
    const auto digest = readJson(sharedData() + "/ct_head_philips_mixed_series/ref/1A_TRAUMA_PLAIN_HEAD_DM_Head_201.nii.digest.json");
    const auto& v = lv.volume;
    ASSERT_EQ(v.dims, (std::array<int, 3>{512, 512, 28}));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(v.spacing_mm[a], digest["pixdim"][a].get<double>(), 0.001);
    // Unsigned 12-bit, intercept −1024: stored 0..1806 → HU −1024..782.
    EXPECT_FLOAT_EQ(lv.report.huMin, static_cast<float>(digest["stored_min"].get<double>() - 1024));
    EXPECT_FLOAT_EQ(lv.report.huMax, static_cast<float>(digest["stored_max"].get<double>() - 1024));
    EXPECT_EQ(test::sha256(test::niftiOrderStored(v, 1, -1024)), digest["voxel_sha256_le_xfastest"].get<std::string>());
    expectNiftiOrigin(v, digest);
    EXPECT_FALSE(lv.report.resampled);
    EXPECT_FALSE(lv.report.tiltCorrected);
}

TEST(VolumeLoader, LosslessCompressedVariantsDecodeToIdenticalHu) {
    const auto ref = load(sharedData() + kMixed).volume;
    for (const char* folder : {"jpeg_lossless_sv1_1.2.840.10008.1.2.4.70", "jpegls_lossless_1.2.840.10008.1.2.4.80",
                               "rle_lossless_1.2.840.10008.1.2.5"}) {
        SCOPED_TRACE(folder);
        const auto v = load(sharedData() + kCompressed + folder).volume;
        ASSERT_EQ(v.dims, ref.dims);
        size_t diff = 0;
        for (size_t i = 0; i < v.hu.size(); ++i) diff += v.hu[i] != ref.hu[i];
        EXPECT_EQ(diff, 0u) << "voxels that differ from the uncompressed series";
        EXPECT_EQ(v.origin_mm, ref.origin_mm);
    }
}

TEST(VolumeLoader, LossyJpeg12BitAppliesItsOwnInterceptPerFile) {
    const auto folder = sharedData() + kCompressed + "jpeg_extended_12bit_lossy_1.2.840.10008.1.2.4.51";
    const auto series = onlyVolume(folder);
    for (const auto& f : series.frames) EXPECT_DOUBLE_EQ(f.rescaleIntercept, -2047) << f.path;
    EXPECT_TRUE(std::any_of(series.warnings.begin(), series.warnings.end(),
                            [](const std::string& w) { return w.find("lossy compressed") != std::string::npos; }));
    const auto lossy = loadSeries(series).volume;
    const auto digest = readJson(sharedData() + kCompressed + "ref_lossy_decoded_by_dcmtk.digest.json");
    // dcmdjpeg + dcm2niix store HU + 2047: our decode must be that, bit for bit.
    EXPECT_EQ(test::sha256(test::niftiOrderStored(lossy, 1, -2047)), digest["voxel_sha256_le_xfastest"].get<std::string>());
    // And close to the lossless HU (manifest: RMSE 1.17 HU, max 12 HU).
    const auto ref = load(sharedData() + kMixed).volume;
    double se = 0, maxErr = 0;
    for (size_t i = 0; i < ref.hu.size(); ++i) {
        const double d = lossy.hu[i] - ref.hu[i];
        se += d * d;
        maxErr = std::max(maxErr, std::abs(d));
    }
    EXPECT_NEAR(std::sqrt(se / static_cast<double>(ref.hu.size())), 1.17, 0.01);
    EXPECT_LE(maxErr, 12.0);
}

TEST(VolumeLoader, GeUncorrectedStackEqualsDcm2niixExactly) {
    LoadOptions o;
    o.correctTilt = false;
    o.resampleUniform = false;
    const auto lv = load(sharedData() + "/ct_head_ge_tilt_varspacing/dicom", o);
    const auto digest = readJson(sharedData() + "/ct_head_ge_tilt_varspacing/ref/_2.nii.digest.json");
    ASSERT_EQ(lv.volume.dims, (std::array<int, 3>{512, 512, 28}));
    // Signed int16, slope 1, intercept 0: stored −1500..2121, where −1500 is PixelPaddingValue
    // (kept as Volume::padding and out of the HU range).
    ASSERT_TRUE(lv.volume.padding.has_value());
    EXPECT_FLOAT_EQ(*lv.volume.padding, -1500);
    EXPECT_GT(lv.report.huMin, -1500);
    EXPECT_FLOAT_EQ(lv.report.huMax, 2121);
    EXPECT_EQ(test::sha256(test::niftiOrderStored(lv.volume, 1, 0)), digest["voxel_sha256_le_xfastest"].get<std::string>());
    EXPECT_NEAR(lv.report.gantryTiltDeg, 18.5, 0.01);
    EXPECT_FALSE(lv.report.tiltCorrected);
}

TEST(VolumeLoader, PhilipsUncorrectedStackEqualsDcm2niixExactly) {
    LoadOptions o;
    o.correctTilt = false;
    const auto lv = load(sharedData() + "/ct_phantom_philips_tilt/dicom", o);
    const auto digest = readJson(sharedData() + "/ct_phantom_philips_tilt/ref/1F_STEREOTAXIS_Head_201.nii.digest.json");
    ASSERT_EQ(lv.volume.dims, (std::array<int, 3>{512, 512, 54}));
    EXPECT_EQ(test::sha256(test::niftiOrderStored(lv.volume, 1, -1024)), digest["voxel_sha256_le_xfastest"].get<std::string>());
}

// Compares our tilt-corrected volume with dcm2niix's in patient space: every 3rd reference voxel
// is mapped through the reference qform to LPS and sampled trilinearly in ours. Reported: the mean
// and 95th percentile of |HU difference| over voxels inside both grids and off the edges of the
// scanned slab (where dcm2niix and we fill differently).
struct Agreement {
    double meanAbs = 0, p95 = 0;
    size_t compared = 0;
};

Agreement compareInPatientSpace(const Volume& ours, const test::Nifti& ref) {
    std::vector<double> diffs;
    const auto sample = [&](const std::array<double, 3>& lps, float& out) {
        double idx[3];
        for (int a = 0; a < 3; ++a) {
            double d = 0;
            for (int c = 0; c < 3; ++c) d += (lps[c] - ours.origin_mm[c]) * ours.axis[a][c];
            idx[a] = d / ours.spacing_mm[a];
            if (idx[a] < 1 || idx[a] > ours.dims[a] - 2) return false;  // one voxel in from the edges
        }
        const int i = static_cast<int>(idx[0]), j = static_cast<int>(idx[1]), k = static_cast<int>(idx[2]);
        const double fx = idx[0] - i, fy = idx[1] - j, fz = idx[2] - k;
        double v = 0;
        for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx)
                    v += (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz) * ours.at(i + dx, j + dy, k + dz);
        out = static_cast<float>(v);
        return true;
    };
    const float refMin = *std::min_element(ref.values.begin(), ref.values.end());
    for (int k = 1; k < ref.dims[2] - 1; k += 3)
        for (int j = 0; j < ref.dims[1]; j += 3)
            for (int i = 0; i < ref.dims[0]; i += 3) {
                const float rv = ref.values[(static_cast<size_t>(k) * ref.dims[1] + j) * ref.dims[0] + i];
                if (rv <= refMin) continue;  // dcm2niix's fill outside the sheared slab
                std::array<double, 3> ras{};
                for (int r = 0; r < 3; ++r) ras[r] = ref.qform[r][0] * i + ref.qform[r][1] * j + ref.qform[r][2] * k + ref.qform[r][3];
                float ov;
                if (!sample({-ras[0], -ras[1], ras[2]}, ov)) continue;
                diffs.push_back(std::abs(static_cast<double>(ov) - rv));
            }
    Agreement a;
    a.compared = diffs.size();
    if (diffs.empty()) return a;
    double sum = 0;
    for (double d : diffs) sum += d;
    a.meanAbs = sum / static_cast<double>(diffs.size());
    std::nth_element(diffs.begin(), diffs.begin() + static_cast<std::ptrdiff_t>(diffs.size() * 95 / 100), diffs.end());
    a.p95 = diffs[diffs.size() * 95 / 100];
    return a;
}

TEST(VolumeLoader, GeTiltCorrectedAgreesWithDcm2niixInPatientSpace) {
    const auto lv = load(sharedData() + "/ct_head_ge_tilt_varspacing/dicom");
    EXPECT_TRUE(lv.report.tiltCorrected);
    EXPECT_TRUE(lv.report.resampled);
    EXPECT_NEAR(lv.report.gantryTiltDeg, 18.5, 0.01);
    const auto& v = lv.volume;
    const auto digest = readJson(sharedData() + "/ct_head_ge_tilt_varspacing/ref/_2_Tilt_Eq_1.nii.digest.json");
    // In-plane grid as dcm2niix's (512 × 611 after the shear is taken out); along the normal we
    // resample at the regular 4.00 mm gap where dcm2niix equalises to 2.62 mm (56 slices).
    EXPECT_EQ(v.dims[0], digest["dim"][0].get<int>());
    EXPECT_EQ(v.dims[1], digest["dim"][1].get<int>());
    EXPECT_NEAR(v.spacing_mm[0], digest["pixdim"][0].get<double>(), 0.001);
    EXPECT_NEAR(v.spacing_mm[1], digest["pixdim"][1].get<double>(), 0.001);
    // Orthonormal axes after correction.
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double d = 0;
            for (int c = 0; c < 3; ++c) d += v.axis[a][c] * v.axis[b][c];
            EXPECT_NEAR(d, a == b ? 1.0 : 0.0, 1e-9);
        }
    const auto ref = test::readNifti(sharedData() + "/ct_head_ge_tilt_varspacing/ref/_2_Tilt_Eq_1.nii.gz");
    const auto agree = compareInPatientSpace(v, ref);
    EXPECT_GT(agree.compared, 100000u);
    // Tolerance: both resample linearly, but on different slice grids (4.00 vs 2.62 mm) across
    // 7 mm gaps, so differences gather at bone edges: mean |ΔHU| ≤ 10 HU, p95 ≤ 40 HU
    // (measured: 6.4 and 24.1 HU).
    EXPECT_LE(agree.meanAbs, 10.0) << "p95 " << agree.p95 << " over " << agree.compared;
    EXPECT_LE(agree.p95, 40.0) << "mean " << agree.meanAbs;
    RecordProperty("mean_abs_hu", std::to_string(agree.meanAbs));
    RecordProperty("p95_abs_hu", std::to_string(agree.p95));
}

TEST(VolumeLoader, PhilipsTiltCorrectedMatchesDcm2niixGrid) {
    const auto lv = load(sharedData() + "/ct_phantom_philips_tilt/dicom");
    const auto digest = readJson(sharedData() + "/ct_phantom_philips_tilt/ref/1F_STEREOTAXIS_Head_201_Tilt_1.nii.digest.json");
    const auto& v = lv.volume;
    EXPECT_TRUE(lv.report.tiltCorrected);
    EXPECT_FALSE(lv.report.resampled);
    EXPECT_EQ(v.dims[0], 512);
    EXPECT_EQ(v.dims[1], digest["dim"][1].get<int>());  // 600 rows hold the sheared extent
    EXPECT_EQ(v.dims[2], digest["dim"][2].get<int>());
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(v.spacing_mm[a], digest["pixdim"][a].get<double>(), 0.001);
    // Only the digest is shared for this output: compare the stored-value range it gives.
    EXPECT_NEAR(lv.report.huMin, digest["stored_min"].get<double>() - 1024, 0.5);
    EXPECT_NEAR(lv.report.huMax, digest["stored_max"].get<double>() - 1024, 5.0);
    // Same grid, same fill (−1024 HU outside the slab): the mean HU agrees within 1 HU.
    double sum = 0;
    for (float x : v.hu) sum += x;
    const double mean = sum / static_cast<double>(v.hu.size());
    EXPECT_NEAR(mean, digest["stored_mean"].get<double>() - 1024, 1.0) << "mean HU " << mean;
}

TEST(VolumeLoader, ResamplingReportsProgressAndCancels) {
    const auto series = onlyVolume(sharedData() + "/ct_head_ge_tilt_varspacing/dicom");
    LoadOptions o;
    int calls = 0;
    o.progress = [&](double, std::string_view stage) {
        EXPECT_EQ(stage, "resample");
        return ++calls < 2;
    };
    EXPECT_THROW(loadSeries(series, o), Cancelled);
    EXPECT_EQ(calls, 2);
}

TEST(VolumeLoader, ProgressAndCancel) {
    const auto series = onlyVolume(sharedData() + kMixed);
    LoadOptions o;
    std::vector<double> seen;
    o.progress = [&](double f, std::string_view stage) {
        EXPECT_EQ(stage, "decode");
        seen.push_back(f);
        return true;
    };
    loadSeries(series, o);
    ASSERT_FALSE(seen.empty());
    EXPECT_DOUBLE_EQ(seen.back(), 1.0);
    o.progress = [](double, std::string_view) { return false; };
    EXPECT_THROW(loadSeries(series, o), Cancelled);
}

TEST(VolumeLoader, AbsurdSizeRefusedBeforeAllocating) {
    auto series = onlyVolume(sharedData() + kMixed);
    LoadOptions o;
    o.maxVoxels = 1000000;  // 512×512×28 = 7.3 M voxels
    try {
        loadSeries(series, o);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("7340032 voxels"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace hdrvr::dicom
