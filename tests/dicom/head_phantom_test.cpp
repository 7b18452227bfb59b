// The built-in head phantom: written through DCMTK, read back through the importer, every voxel
// equal to the analytic model; tissue classes present with their HU. Every attribute the writer sets
// reads back (DCMTK) as the importer reports it, and dicom3tools' dciodvfy, an independent
// implementation of the PS3.3 module tables, finds no error in the files.
#include "dicom/head_phantom.h"
#include "dicom/dcmtk_io.h"
#include "dicom/series_scanner.h"
#include "dicom/uid.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "render/head_phantom_volume.h"
#include "support/dicom_files.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcdict.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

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

// One generator of the phantom's voxels: the volume built straight from the model (for the viewer's
// and the renderers' tests) holds exactly what the DICOM series of the same grid holds.
TEST(HeadPhantom, TheModelVolumeIsWhatTheSeriesHolds) {
    test::TempDir t("hdrvr-phantom-model");
    HeadPhantomSpec spec;
    spec.columns = spec.rows = 48;
    spec.slices = 20;
    spec.pixel_mm = 200.0 / 48;
    spec.slice_mm = 8;
    writeHeadPhantom(t.path, spec);
    const auto scan = scanSeries(t.path);
    ASSERT_EQ(scan.series.size(), 1u);
    const Volume read = loadSeries(scan.series.front()).volume;
    const Volume model = headPhantomVolume({48, 48, 20}, {spec.pixel_mm, spec.pixel_mm, spec.slice_mm});
    ASSERT_EQ(model.dims, read.dims);
    // ImagePositionPatient and PixelSpacing are written with 4 decimals.
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(model.origin_mm[a], read.origin_mm[a], 1e-4) << "axis " << a;
        EXPECT_NEAR(model.spacing_mm[a], read.spacing_mm[a], 1e-4) << "axis " << a;
    }
    size_t wrong = 0;
    for (size_t i = 0; i < model.hu.size(); ++i) wrong += model.hu[i] != read.hu[i];
    EXPECT_EQ(wrong, 0u);
    EXPECT_TRUE(model.values_hu);
    EXPECT_EQ(model.modality, "CT");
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

TEST(HeadPhantom, OrientationOptionsReachTheFilesAndTheGeometry) {
    // Acquired coronal (rows run inferior), stacked against the normal, feet first, with the bead.
    const auto dir = std::filesystem::temp_directory_path() / ("hdrvr-phantom-orient-" + std::to_string(::getpid()));
    HeadPhantomSpec spec;
    spec.columns = 40, spec.rows = 30, spec.slices = 12;
    spec.pixel_mm = 5, spec.slice_mm = 8;
    spec.orientation = {1, 0, 0, 0, 0, -1};
    spec.reverse_stack = true;
    spec.patient_position = "FFS";
    spec.left_marker = true;
    writeHeadPhantom(dir, spec);
    const auto scan = scanSeries(dir);
    ASSERT_EQ(scan.series.size(), 1u);
    const auto v = loadSeries(scan.series.front()).volume;
    std::filesystem::remove_all(dir);
    EXPECT_EQ(v.dims, (std::array<int, 3>{40, 30, 12}));
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(v.axis[0][c], (std::array<double, 3>{1, 0, 0})[size_t(c)], 1e-9);
        EXPECT_NEAR(v.axis[1][c], (std::array<double, 3>{0, 0, -1})[size_t(c)], 1e-9);
    }
    // Centred on the head: the voxel box's centre is the origin whatever the stacking.
    for (int c = 0; c < 3; ++c) {
        double centre = v.origin_mm[size_t(c)];
        for (int a = 0; a < 3; ++a) centre += v.axis[size_t(a)][size_t(c)] * v.spacing_mm[size_t(a)] * (v.dims[size_t(a)] - 1) / 2;
        EXPECT_NEAR(centre, 0, 1e-3) << c;
    }
    // The bead (3000 HU) is on the patient's left: every voxel holding it has x > 0.
    int bead = 0, right = 0;
    for (int k = 0; k < v.dims[2]; ++k)
        for (int j = 0; j < v.dims[1]; ++j)
            for (int i = 0; i < v.dims[0]; ++i)
                if (v.at(i, j, k) == 3000.0f) {
                    ++bead;
                    double x = v.origin_mm[0];
                    const int ijk[3] = {i, j, k};
                    for (int a = 0; a < 3; ++a) x += v.axis[size_t(a)][0] * v.spacing_mm[size_t(a)] * ijk[a];
                    right += x < 0;
                }
    EXPECT_GT(bead, 0);
    EXPECT_EQ(right, 0);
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

namespace fs = std::filesystem;

// Writers here make their own output folder.
struct TempDir : test::TempDir {
    TempDir() : test::TempDir("hdrvr-phantom-conf", false) {}
};

// What `hdrvr phantom --size N --slices M` writes (src/app/cmd_phantom.cpp): a 200 × 200 × 160 mm field.
HeadPhantomSpec cliSpec(int size, int slices) {
    HeadPhantomSpec s;
    s.columns = s.rows = size;
    s.slices = slices;
    s.pixel_mm = 200.0 / size;
    s.slice_mm = 160.0 / slices;
    return s;
}

std::vector<fs::path> dicomFiles(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".dcm") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

TEST(HeadPhantom, SeriesDescriptionSaysThicknessAndGrid) {
    EXPECT_EQ(headPhantomSeriesDescription({}), "HEAD PHANTOM 2.5MM 160x160x64");
    EXPECT_EQ(headPhantomSeriesDescription(cliSpec(64, 8)), "HEAD PHANTOM 20MM 64x64x8");
    HeadPhantomSpec odd = cliSpec(96, 7);
    odd.rows = 80;
    EXPECT_EQ(headPhantomSeriesDescription(odd), "HEAD PHANTOM 22.8571MM 96x80x7");
}

TEST(HeadPhantom, EveryWriteIsANewStudyWithTheSamePixels) {
    // UIDs are unique per write and per instance (PS3.5 §9.1): writing the same spec twice gives
    // two studies whose images are the same.
    TempDir a, b;
    const HeadPhantomSpec spec = cliSpec(16, 3);
    writeHeadPhantom(a.path, spec);
    writeHeadPhantom(b.path, spec);
    const auto sa = scanSeries(a.path), sb = scanSeries(b.path);
    ASSERT_EQ(sa.series.size(), 1u);
    ASSERT_EQ(sb.series.size(), 1u);
    EXPECT_NE(sa.series[0].uid, sb.series[0].uid);
    std::set<std::string> instances;
    for (const auto* s : {&sa.series[0], &sb.series[0]})
        for (const auto& f : s->frames) EXPECT_TRUE(instances.insert(f.sopInstanceUid).second) << f.sopInstanceUid;
    EXPECT_EQ(instances.size(), 6u);
    EXPECT_EQ(loadSeries(sa.series[0]).volume.hu, loadSeries(sb.series[0]).volume.hu);
}

TEST(HeadPhantom, UnknownPatientPositionIsRefusedByName) {
    TempDir t;
    HeadPhantomSpec spec = cliSpec(16, 2);
    spec.patient_position = "HEADFIRST";
    try {
        writeHeadPhantom(t.path, spec);
        FAIL() << "wrote a PatientPosition that is not a defined term";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'HEADFIRST'"), std::string::npos) << m;
        EXPECT_NE(m.find("HFS"), std::string::npos) << "lists the valid terms: " << m;
    }
    EXPECT_FALSE(fs::exists(t.path / "CT0001.dcm"));
}

// Text of a DICOM element as DCMTK reads it (values joined by '\').
std::string text(DcmElement* e) {
    OFString v;
    if (e->getOFStringArray(v).bad()) return "<unreadable>";
    return v.c_str();
}

std::vector<double> numbers(const std::string& s) {
    std::vector<double> v;
    std::stringstream in(s);
    std::string part;
    while (std::getline(in, part, '\\')) v.push_back(std::stod(part));
    return v;
}

// Seconds since the epoch of a UTC DA + TM pair ("YYYYMMDD", "HHMMSS").
long long utcSeconds(const std::string& da, const std::string& tm) {
    using namespace std::chrono;
    const year_month_day ymd{year{std::stoi(da.substr(0, 4))}, month{static_cast<unsigned>(std::stoi(da.substr(4, 2)))},
                             day{static_cast<unsigned>(std::stoi(da.substr(6, 2)))}};
    return duration_cast<seconds>(sys_days{ymd}.time_since_epoch()).count() + std::stoll(tm.substr(0, 2)) * 3600 +
           std::stoll(tm.substr(2, 2)) * 60 + std::stoll(tm.substr(4, 2));
}

TEST(HeadPhantom, EveryWrittenAttributeReadsBackAsTheImporterReportsIt) {
    // A non-square, odd-sized series with a thickness that is no round number, so that rows and
    // columns, or thickness and spacing, cannot be swapped or rounded unseen.
    TempDir t;
    HeadPhantomSpec spec;
    spec.columns = 48;
    spec.rows = 40;
    spec.slices = 5;
    spec.pixel_mm = 4.5;
    spec.slice_mm = 160.0 / 7;
    const auto before = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    writeHeadPhantom(t.path, spec);
    const auto after = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();

    const auto scan = scanSeries(t.path);
    ASSERT_EQ(scan.series.size(), 1u);
    const SeriesInfo& s = scan.series[0];
    EXPECT_TRUE(s.warnings.empty());
    const Volume v = loadSeries(s).volume;
    ASSERT_EQ(v.dims, (std::array<int, 3>{48, 40, 5}));
    const std::array<double, 3> voxel{spec.pixel_mm, spec.pixel_mm, spec.slice_mm};
    const double x0 = -(spec.columns - 1) * spec.pixel_mm / 2, y0 = -(spec.rows - 1) * spec.pixel_mm / 2,
                 z0 = -(spec.slices - 1) * spec.slice_mm / 2;
    // Positions and in-plane spacing are written with 4 decimals (DS): half of 1e-4 mm off at most.
    constexpr double kDsMm = 0.5e-4 + 1e-12;

    const auto files = dicomFiles(t.path);
    ASSERT_EQ(files.size(), 5u);
    std::set<std::string> instanceUids, studyUids, frameUids, studyTimes;
    for (size_t n = 0; n < files.size(); ++n) {
        SCOPED_TRACE(files[n].filename().string());
        const HeaderRead hr = readFrameHeaders(files[n]);
        ASSERT_EQ(hr.frames.size(), 1u) << hr.error;
        const FrameHeader& f = hr.frames[0];
        EXPECT_TRUE(f.warnings.empty());
        // The importer's slice for this file: s.frames is sorted along the normal, as v is.
        const auto at = std::find_if(s.frames.begin(), s.frames.end(), [&](const FrameHeader& g) { return g.path == f.path; });
        ASSERT_NE(at, s.frames.end());
        const int k = static_cast<int>(at - s.frames.begin());
        EXPECT_EQ(at->sopInstanceUid, f.sopInstanceUid);

        DcmFileFormat ff;
        ASSERT_TRUE(ff.loadFile(files[n].c_str()).good());
        DcmDataset* ds = ff.getDataset();
        std::string studyDate, studyTime;
        // One check per attribute the writer sets; an attribute without one fails below, so the
        // writer cannot gain an attribute this test does not read back.
        const std::map<DcmTagKey, std::function<void(const std::string&)>> checks{
            {DCM_SOPClassUID, [&](const std::string& x) { EXPECT_EQ(x, UID_CTImageStorage); EXPECT_EQ(x, f.sopClassUid); }},
            {DCM_SOPInstanceUID, [&](const std::string& x) {
                 EXPECT_TRUE(isValidUid(x)) << x;
                 EXPECT_EQ(x, f.sopInstanceUid);
                 instanceUids.insert(x);
             }},
            {DCM_StudyInstanceUID, [&](const std::string& x) { EXPECT_TRUE(isValidUid(x)) << x; studyUids.insert(x); }},
            {DCM_SeriesInstanceUID, [&](const std::string& x) {
                 EXPECT_TRUE(isValidUid(x)) << x;
                 EXPECT_EQ(x, f.seriesUid);
                 EXPECT_EQ(x, s.uid);
             }},
            {DCM_FrameOfReferenceUID, [&](const std::string& x) { EXPECT_TRUE(isValidUid(x)) << x; frameUids.insert(x); }},
            {DCM_TimezoneOffsetFromUTC, [&](const std::string& x) { EXPECT_EQ(x, "+0000"); }},
            {DCM_ImageType, [&](const std::string& x) { EXPECT_EQ(x, "ORIGINAL\\PRIMARY\\AXIAL"); EXPECT_EQ(x, f.imageType); }},
            {DCM_Modality, [&](const std::string& x) {
                 EXPECT_EQ(x, "CT");
                 EXPECT_EQ(x, s.modality);
                 EXPECT_EQ(x, v.modality);
             }},
            {DCM_Manufacturer, [&](const std::string& x) { EXPECT_EQ(x, "hdrvr"); }},
            {DCM_PatientName, [&](const std::string& x) {
                 EXPECT_EQ(x, "PHANTOM^HEAD");
                 EXPECT_EQ(x, f.patientName);
                 EXPECT_EQ(x, s.patientName);
             }},
            {DCM_PatientID, [&](const std::string& x) {
                 EXPECT_EQ(x, "HDRVR-PHANTOM");
                 EXPECT_EQ(x, f.patientId);
                 EXPECT_EQ(x, s.patientId);
             }},
            {DCM_PatientBirthDate, [&](const std::string& x) { EXPECT_EQ(x, ""); }},
            {DCM_PatientSex, [&](const std::string& x) { EXPECT_EQ(x, "O"); }},
            {DCM_StudyDate, [&](const std::string& x) { studyDate = x; }},
            {DCM_StudyTime, [&](const std::string& x) { studyTime = x; }},
            {DCM_SeriesDate, [&](const std::string& x) { EXPECT_EQ(x, studyDate); }},  // tags come in order: Study before Series
            {DCM_SeriesTime, [&](const std::string& x) { EXPECT_EQ(x, studyTime); }},
            {DCM_ReferringPhysicianName, [&](const std::string& x) { EXPECT_EQ(x, ""); }},
            {DCM_StudyID, [&](const std::string& x) { EXPECT_EQ(x, "1"); }},
            {DCM_AccessionNumber, [&](const std::string& x) { EXPECT_EQ(x, ""); }},
            {DCM_PositionReferenceIndicator, [&](const std::string& x) { EXPECT_EQ(x, ""); }},
            {DCM_StudyDescription, [&](const std::string& x) { EXPECT_EQ(x, "hdrvr built-in head phantom"); }},
            {DCM_SeriesDescription, [&](const std::string& x) {
                 EXPECT_EQ(x, "HEAD PHANTOM 22.8571MM 48x40x5");
                 EXPECT_EQ(x, f.description);
                 EXPECT_EQ(x, s.description);
                 EXPECT_EQ(x, v.description);
             }},
            {DCM_BodyPartExamined, [&](const std::string& x) { EXPECT_EQ(x, "HEAD"); }},
            {DCM_PatientPosition, [&](const std::string& x) { EXPECT_EQ(x, "HFS"); }},
            {DCM_SeriesNumber, [&](const std::string& x) {
                 EXPECT_EQ(x, "1");
                 EXPECT_EQ(f.seriesNumber, 1);
                 EXPECT_EQ(s.number, 1);
             }},
            {DCM_InstanceNumber, [&](const std::string& x) {
                 EXPECT_EQ(x, std::to_string(n + 1));
                 EXPECT_EQ(f.instanceNumber, static_cast<int>(n) + 1);
             }},
            {DCM_AcquisitionNumber, [&](const std::string& x) { EXPECT_EQ(x, "1"); EXPECT_EQ(f.acquisitionNumber, 1); }},
            {DCM_ImagePositionPatient, [&](const std::string& x) {
                 const auto p = numbers(x);
                 ASSERT_EQ(p.size(), 3u);
                 ASSERT_TRUE(f.position);
                 const std::array<double, 3> want{x0, y0, z0 + static_cast<double>(n) * spec.slice_mm};
                 for (int a = 0; a < 3; ++a) {
                     EXPECT_EQ(p[a], (*f.position)[a]);
                     EXPECT_NEAR(p[a], want[a], kDsMm) << "axis " << a;
                 }
                 // The importer's volume puts slice k at the file's position, on the regular grid it
                 // fits to all positions: each was rounded by up to kDsMm, so the fit is off by twice that.
                 EXPECT_NEAR(v.origin_mm[0], p[0], 1e-9);
                 EXPECT_NEAR(v.origin_mm[1], p[1], 1e-9);
                 EXPECT_NEAR(v.origin_mm[2] + k * v.spacing_mm[2], p[2], 2 * kDsMm);
             }},
            {DCM_ImageOrientationPatient, [&](const std::string& x) {
                 EXPECT_EQ(x, "1\\0\\0\\0\\1\\0");
                 ASSERT_TRUE(f.orientation);
                 EXPECT_EQ(*f.orientation, (std::array<double, 6>{1, 0, 0, 0, 1, 0}));
                 EXPECT_EQ(v.axis, (std::array<std::array<double, 3>, 3>{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}));
             }},
            {DCM_PixelSpacing, [&](const std::string& x) {
                 const auto p = numbers(x);
                 ASSERT_EQ(p.size(), 2u);
                 ASSERT_TRUE(f.pixelSpacing);
                 EXPECT_EQ(p[0], (*f.pixelSpacing)[0]);
                 EXPECT_EQ(p[1], (*f.pixelSpacing)[1]);
                 EXPECT_NEAR(p[0], spec.pixel_mm, kDsMm);
                 EXPECT_EQ(v.spacing_mm[0], p[1]);  // PixelSpacing is row spacing (along j), then column spacing (along i)
                 EXPECT_EQ(v.spacing_mm[1], p[0]);
                 EXPECT_EQ(s.spacing_mm[0], p[1]);
             }},
            {DCM_SliceThickness, [&](const std::string& x) {
                 // Full DS precision: the voxels integrate over exactly slice_mm; the importer's
                 // spacing comes from the positions (4 decimals), so it agrees to 1e-4 mm.
                 ASSERT_TRUE(f.sliceThickness);
                 EXPECT_EQ(std::stod(x), *f.sliceThickness);
                 EXPECT_NEAR(*f.sliceThickness, spec.slice_mm, 1e-12);
                 EXPECT_NEAR(v.spacing_mm[2], *f.sliceThickness, 1e-4);
                 EXPECT_NEAR(s.spacing_mm[2], *f.sliceThickness, 1e-4);
             }},
            {DCM_KVP, [&](const std::string& x) { EXPECT_EQ(x, "120"); }},
            {DCM_SamplesPerPixel, [&](const std::string& x) { EXPECT_EQ(x, "1"); EXPECT_EQ(f.samplesPerPixel, 1); }},
            {DCM_PhotometricInterpretation, [&](const std::string& x) { EXPECT_EQ(x, "MONOCHROME2"); EXPECT_EQ(f.photometric, x); }},
            {DCM_Rows, [&](const std::string& x) {
                 EXPECT_EQ(x, "40");
                 EXPECT_EQ(f.rows, 40);
                 EXPECT_EQ(s.dims[1], 40);
             }},
            {DCM_Columns, [&](const std::string& x) {
                 EXPECT_EQ(x, "48");
                 EXPECT_EQ(f.columns, 48);
                 EXPECT_EQ(s.dims[0], 48);
             }},
            {DCM_BitsAllocated, [&](const std::string& x) { EXPECT_EQ(x, "16"); EXPECT_EQ(f.bitsAllocated, 16); }},
            {DCM_BitsStored, [&](const std::string& x) { EXPECT_EQ(x, "12"); EXPECT_EQ(f.bitsStored, 12); }},
            {DCM_HighBit, [&](const std::string& x) { EXPECT_EQ(x, "11"); EXPECT_EQ(f.highBit, 11); }},
            {DCM_PixelRepresentation, [&](const std::string& x) { EXPECT_EQ(x, "0"); EXPECT_EQ(f.pixelRepresentation, 0); }},
            {DCM_RescaleIntercept, [&](const std::string& x) { EXPECT_EQ(x, "-1024"); EXPECT_EQ(f.rescaleIntercept, -1024); }},
            {DCM_RescaleSlope, [&](const std::string& x) { EXPECT_EQ(x, "1"); EXPECT_EQ(f.rescaleSlope, 1); }},
            {DCM_RescaleType, [&](const std::string& x) { EXPECT_EQ(x, "HU"); }},
            {DCM_WindowCenter, [&](const std::string& x) { EXPECT_EQ(x, "40"); }},
            {DCM_WindowWidth, [&](const std::string& x) { EXPECT_EQ(x, "400"); }},
        };
        std::set<DcmTagKey> seen;
        for (unsigned long e = 0; e < ds->card(); ++e) {
            DcmElement* el = ds->getElement(e);
            const DcmTagKey tag = el->getTag().getXTag();
            seen.insert(tag);
            if (tag == DCM_PixelData) {
                // Stored values + intercept are the importer's HU, and the model's partial-volume HU.
                Uint16* px = nullptr;
                ASSERT_TRUE(el->getUint16Array(px).good());
                ASSERT_EQ(el->getLength(), 48u * 40u * 2u);
                size_t wrong = 0, model = 0;
                for (int j = 0; j < 40; ++j)
                    for (int i = 0; i < 48; ++i) {
                        const float hu = static_cast<float>(px[j * 48 + i]) - 1024.0f;
                        wrong += v.at(i, j, k) != hu;
                        model += headPhantomVoxelHu(x0 + i * spec.pixel_mm, y0 + j * spec.pixel_mm,
                                                    z0 + static_cast<double>(n) * spec.slice_mm, voxel) != hu;
                    }
                EXPECT_EQ(wrong, 0u);
                EXPECT_EQ(model, 0u);
                continue;
            }
            const auto c = checks.find(tag);
            if (c == checks.end()) {
                DcmTag named(tag);
                ADD_FAILURE() << "the writer sets " << named.toString() << " " << named.getTagName()
                              << " = '" << text(el) << "', which this test does not read back";
                continue;
            }
            c->second(text(el));
        }
        for (const auto& [tag, check] : checks) {
            DcmTag named(tag);
            EXPECT_TRUE(seen.count(tag)) << "missing " << named.toString() << " " << named.getTagName();
        }
        EXPECT_TRUE(seen.count(DCM_PixelData));
        // Study date and time: the moment of the write, UTC (TimezoneOffsetFromUTC +0000).
        ASSERT_EQ(studyDate.size(), 8u) << studyDate;
        ASSERT_EQ(studyTime.size(), 6u) << studyTime;
        const long long when = utcSeconds(studyDate, studyTime);
        EXPECT_GE(when, before - 1);
        EXPECT_LE(when, after);
        studyTimes.insert(studyDate + studyTime);

        // File meta information (PS3.10 §7.1), written by DCMTK from the dataset.
        DcmMetaInfo* meta = ff.getMetaInfo();
        OFString mediaClass, mediaInstance, syntax;
        EXPECT_TRUE(meta->findAndGetOFString(DCM_MediaStorageSOPClassUID, mediaClass).good());
        EXPECT_TRUE(meta->findAndGetOFString(DCM_MediaStorageSOPInstanceUID, mediaInstance).good());
        EXPECT_TRUE(meta->findAndGetOFString(DCM_TransferSyntaxUID, syntax).good());
        EXPECT_EQ(std::string(mediaClass.c_str()), f.sopClassUid);
        EXPECT_EQ(std::string(mediaInstance.c_str()), f.sopInstanceUid);
        EXPECT_EQ(std::string(syntax.c_str()), UID_LittleEndianExplicitTransferSyntax);
        EXPECT_EQ(f.transferSyntax, UID_LittleEndianExplicitTransferSyntax);
    }
    // One study, series and frame of reference, written at one moment; an instance UID per file; all distinct.
    EXPECT_EQ(instanceUids.size(), 5u);
    ASSERT_EQ(studyUids.size(), 1u);
    ASSERT_EQ(frameUids.size(), 1u);
    EXPECT_EQ(studyTimes.size(), 1u);
    std::set<std::string> all(instanceUids);
    all.insert(*studyUids.begin());
    all.insert(*frameUids.begin());
    all.insert(s.uid);
    EXPECT_EQ(all.size(), 8u);
}

// dicom3tools' dciodvfy (IOD conformance, PS3.3 module tables) on every file of a written series,
// dcentvfy (the same patient, study, series and frame of reference in every file) on the whole
// series. Returns every line they print that is not an accepted one, with the file it is about.
// None of their warnings is accepted today: the phantom gets none.
std::vector<std::string> validatorFindings(const fs::path& dir) {
    const std::string dciodvfy = HDRVR_DCIODVFY, dcentvfy = HDRVR_DCENTVFY;
    std::vector<std::string> findings;
    const auto run = [&](const std::string& tool, const std::string& args, const std::string& about) {
        const std::string cmd = tool + " " + args + " 2>&1";
        FILE* p = ::popen(cmd.c_str(), "r");
        if (!p) {
            findings.push_back(about + ": cannot run " + tool);
            return;
        }
        std::string out;
        std::array<char, 4096> buf;
        size_t got;
        while ((got = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), got);
        ::pclose(p);
        std::stringstream lines(out);
        std::string line;
        // dciodvfy names the IOD it checked against ("CTImage") on a line of its own.
        while (std::getline(lines, line))
            if (!line.empty() && line != "CTImage") findings.push_back(about + ": " + line);
    };
    std::string all;
    for (const auto& f : dicomFiles(dir)) {
        run(dciodvfy, "'" + f.string() + "'", f.filename().string());
        all += " '" + f.string() + "'";
    }
    run(dcentvfy, all, "series");
    return findings;
}

TEST(HeadPhantom, Dicom3toolsFindNoErrorAtAnySize) {
    // dicom3tools is a build dependency (packaging/debian-build-deps.txt): a missing validator is a
    // failure, never a skip.
    for (const char* tool : {HDRVR_DCIODVFY, HDRVR_DCENTVFY})
        ASSERT_TRUE(fs::exists(tool)) << "'" << tool << "' not found: install dicom3tools (packaging/debian-build-deps.txt)";
    HeadPhantomSpec nonSquare = cliSpec(96, 7);  // columns ≠ rows, a thickness that is no round number
    nonSquare.rows = 128;
    const struct {
        const char* name;
        HeadPhantomSpec spec;
    } cases[] = {
        {"64x64x8", cliSpec(64, 8)},
        {"default 160x160x64", HeadPhantomSpec{}},
        {"96x128x7", nonSquare},
        {"CLI minimum 16x16x2", cliSpec(16, 2)},
    };
    for (const auto& c : cases) {
        TempDir t;
        writeHeadPhantom(t.path, c.spec);
        ASSERT_EQ(dicomFiles(t.path).size(), static_cast<size_t>(c.spec.slices));
        const auto findings = validatorFindings(t.path);
        std::string all;
        for (const auto& l : findings) all += "\n  " + l;
        EXPECT_TRUE(findings.empty()) << c.name << ": dicom3tools report" << all;
    }
}

// The check itself: files that lack a Type 2 attribute and carry a UID with a leading zero (what the
// phantom used to write) do give findings, so an empty list above means something.
TEST(HeadPhantom, Dicom3toolsCatchWhatThePhantomUsedToGetWrong) {
    TempDir t;
    writeHeadPhantom(t.path, cliSpec(16, 2));
    const auto file = dicomFiles(t.path).front();
    DcmFileFormat ff;
    ASSERT_TRUE(ff.loadFile(file.c_str()).good());
    ff.getDataset()->findAndDeleteElement(DCM_StudyDate);
    ff.getDataset()->putAndInsertString(DCM_FrameOfReferenceUID, "2.25.2389104471625843370199411021.4.0000");
    ASSERT_TRUE(ff.saveFile(file.c_str(), EXS_LittleEndianExplicit).good());
    const auto findings = validatorFindings(t.path);
    const auto has = [&](const std::string& what) {
        return std::any_of(findings.begin(), findings.end(), [&](const std::string& l) {
            return l.find("Error") != std::string::npos && l.find(what) != std::string::npos;
        });
    };
    EXPECT_TRUE(has("StudyDate")) << findings.size() << " findings";
    EXPECT_TRUE(has("Leading zeroes")) << findings.size() << " findings";
}

}  // namespace
}  // namespace hdrvr::dicom
