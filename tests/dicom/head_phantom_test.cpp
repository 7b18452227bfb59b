// The built-in head phantom: written through DCMTK, read back through the importer, every voxel
// equal to the analytic model; tissue classes present with their HU.
#include "dicom/head_phantom.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "hdr/error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <vector>
#include <unistd.h>

namespace hdrvr::dicom {
namespace {

// Writing reports each slice through the progress callback (from the writer threads, one at a time,
// counting up); a false from the listener stops the writing.
TEST(HeadPhantom, WritingReportsSlicesAndCancels) {
    const auto dir = std::filesystem::temp_directory_path() / ("hdrvr-phantom-progress-" + std::to_string(::getpid()));
    HeadPhantomSpec spec;
    spec.columns = spec.rows = 32;
    spec.slices = 24;
    std::vector<std::int64_t> done;
    writeHeadPhantom(dir, spec, [&](const ProgressReport& r) {
        EXPECT_EQ(r.stage, "write");
        EXPECT_EQ(r.unit, "slices");
        EXPECT_EQ(r.total, 24);
        done.push_back(r.done);
        return true;
    });
    ASSERT_EQ(done.size(), 24u);
    for (size_t i = 0; i < done.size(); ++i) EXPECT_EQ(done[i], static_cast<std::int64_t>(i + 1));
    std::filesystem::remove_all(dir);
    EXPECT_THROW(writeHeadPhantom(dir, spec, [](const ProgressReport& r) { return r.done < 3; }), Cancelled);
    size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
    EXPECT_LT(files, 24u);
    std::filesystem::remove_all(dir);
}

TEST(HeadPhantom, RoundTripsExactlyThroughDicom) {
    const auto dir = std::filesystem::temp_directory_path() / ("hdrvr-phantom-test-" + std::to_string(::getpid()));
    HeadPhantomSpec spec;
    writeHeadPhantom(dir, spec);
    const auto scan = scanSeries(dir);
    ASSERT_EQ(scan.series.size(), 1u);
    const auto& s = scan.series.front();
    EXPECT_EQ(s.modality, "CT");
    EXPECT_EQ(s.dims, (std::array<int, 3>{160, 160, 64}));
    EXPECT_NEAR(s.spacing_mm[0], 1.25, 1e-6);
    EXPECT_NEAR(s.spacing_mm[2], 2.5, 1e-6);
    EXPECT_TRUE(s.warnings.empty());
    const auto v = loadSeries(s).volume;
    std::filesystem::remove_all(dir);
    size_t wrong = 0;
    std::map<float, size_t> classes;
    for (int k = 0; k < v.dims[2]; ++k)
        for (int j = 0; j < v.dims[1]; ++j)
            for (int i = 0; i < v.dims[0]; ++i) {
                const double x = v.origin_mm[0] + i * v.spacing_mm[0], y = v.origin_mm[1] + j * v.spacing_mm[1],
                             z = v.origin_mm[2] + k * v.spacing_mm[2];
                const float expected = headPhantomVoxelHu(x, y, z, v.spacing_mm);
                wrong += v.at(i, j, k) != expected;
                classes[v.at(i, j, k)]++;
            }
    EXPECT_EQ(wrong, 0u);
    // Air, fat, CSF, white and grey matter, skin, bone, teeth: all present in quantity.
    size_t pure = 0;
    for (float hu : {-1000.f, -100.f, 5.f, 28.f, 40.f, 50.f, 600.f, 1500.f, 2800.f}) {
        EXPECT_GT(classes[hu], 100u) << "HU " << hu;
        pure += classes[hu];
    }
    // Boundary voxels hold partial-volume mixtures (not one of the tissue values): a few percent.
    const size_t mixed = v.voxelCount() - pure;
    EXPECT_GT(mixed, v.voxelCount() / 100);
    EXPECT_LT(mixed, v.voxelCount() / 4);
}

TEST(HeadPhantom, BoundaryVoxelsHoldThePartialVolumeMean) {
    const std::array<double, 3> voxel{1.25, 1.25, 2.5};
    // Inside a tissue the voxel is the tissue.
    EXPECT_EQ(headPhantomVoxelHu(0, 0, 0, voxel), 28);
    EXPECT_EQ(headPhantomVoxelHu(0, 0, 200, voxel), -1000);
    // Centred on the head outline's top (z = 110 mm, skin 50 HU below, air above): about half each.
    const float top = headPhantomVoxelHu(0, 0, 110, voxel);
    EXPECT_GT(top, -700);
    EXPECT_LT(top, -250);
    // Moving the voxel up through the outline, the mixture falls monotonically from skin to air.
    float last = 51;
    for (double z = 108.5; z <= 111.5; z += 0.25) {
        const float hu = headPhantomVoxelHu(0, 0, z, voxel);
        EXPECT_LE(hu, last) << "z " << z;
        last = hu;
    }
    EXPECT_EQ(last, -1000);
}

TEST(HeadPhantom, ModelHasSinusAirInsideTheHead) {
    EXPECT_EQ(headPhantomHu(28, -52, -46), -1000);   // maxillary sinus
    EXPECT_EQ(headPhantomHu(0, -84, 30), -1000);     // frontal sinus
    EXPECT_EQ(headPhantomHu(11, 5, 15), 5);          // lateral ventricle
    EXPECT_EQ(headPhantomHu(0, 0, 0), 28);           // white matter
    EXPECT_EQ(headPhantomHu(0, 0, 200), -1000);      // outside
    EXPECT_EQ(headPhantomHu(0, -63, -70), 2800);     // incisor
}

TEST(HeadPhantom, DefaultLoadsThroughTheImporter) {
    const auto v = loadDefaultPhantom();
    EXPECT_EQ(v.dims, (std::array<int, 3>{160, 160, 64}));
    EXPECT_EQ(v.modality, "CT");
    EXPECT_EQ(v.hu.size(), v.voxelCount());
}

}  // namespace
}  // namespace hdrvr::dicom
