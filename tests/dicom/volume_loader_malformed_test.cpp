// Broken input, made here with DCMTK: never a crash, never a whole scan aborted, always a clear
// per-file message (STYLE.md §6, "Malformed inputs").
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "support/dicom_files.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcvrlo.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>

namespace hdrvr::dicom {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

// "s<k>.dcm" (snprintf: GCC 12 warns falsely, -Wrestrict, on literal + std::string chains).
std::string sliceName(int k) {
    char b[32];
    std::snprintf(b, sizeof b, "s%d.dcm", k);
    return b;
}

// An 8×8 signed CT slice at z; `edit` changes the dataset before it is saved.
void writeSlice(const fs::path& file, double z, int index, const std::function<void(DcmDataset&)>& edit = {}) {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    const std::string uid = "2.25.99887766554433221100" + std::to_string(index);
    ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
    ds->putAndInsertString(DCM_SOPInstanceUID, uid.c_str());
    ds->putAndInsertString(DCM_SeriesInstanceUID, "2.25.1122334455");
    ds->putAndInsertString(DCM_Modality, "CT");
    ds->putAndInsertString(DCM_SeriesNumber, "7");
    ds->putAndInsertString(DCM_ImageType, "ORIGINAL\\PRIMARY\\AXIAL");
    ds->putAndInsertString(DCM_ImagePositionPatient, ("0\\0\\" + std::to_string(z)).c_str());
    ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
    ds->putAndInsertString(DCM_PixelSpacing, "0.5\\0.5");
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_Rows, 8);
    ds->putAndInsertUint16(DCM_Columns, 8);
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 1);
    ds->putAndInsertString(DCM_RescaleIntercept, "0");
    ds->putAndInsertString(DCM_RescaleSlope, "1");
    std::vector<Uint16> px(64);
    for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<Uint16>(static_cast<int16_t>(index * 100 + static_cast<int>(i) - 1000));
    ds->putAndInsertUint16Array(DCM_PixelData, px.data(), 64);
    if (edit) edit(*ds);
    ASSERT_TRUE(ff.saveFile(file.c_str(), EXS_LittleEndianExplicit).good());
}

void writeStack(const fs::path& dir, int n, const std::function<void(DcmDataset&, int)>& edit = {}) {
    for (int k = 0; k < n; ++k)
        writeSlice(dir / sliceName(k), 2.0 * k, k, [&](DcmDataset& d) {
            if (edit) edit(d, k);
        });
}

const SeriesInfo* volumeIn(const ScanReport& r) {
    for (const auto& s : r.series)
        if (s.kind == "volume") return &s;
    return nullptr;
}

std::string loadError(const SeriesInfo& s) {
    try {
        loadSeries(s);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

bool anyContains(const std::vector<std::string>& v, const std::string& what) {
    return std::any_of(v.begin(), v.end(), [&](const std::string& s) { return s.find(what) != std::string::npos; });
}

TEST(Malformed, ValidSyntheticStackLoads) {
    TempDir t;
    writeStack(t.path, 4);
    const auto r = scanSeries(t.path);
    ASSERT_NE(volumeIn(r), nullptr);
    const auto lv = loadSeries(*volumeIn(r));
    EXPECT_EQ(lv.volume.dims, (std::array<int, 3>{8, 8, 4}));
    EXPECT_NEAR(lv.volume.spacing_mm[2], 2.0, 1e-9);
    EXPECT_FLOAT_EQ(lv.volume.at(0, 0, 3), 300 - 1000);  // signed values survive
}

TEST(Malformed, TruncatedFilesAreReportedPerFileAndTheRestLoads) {
    TempDir t;
    writeStack(t.path, 4);
    // Cut one file inside its pixel data and one inside its header.
    const auto cut = [](const fs::path& f, uintmax_t keep) { fs::resize_file(f, keep); };
    const auto full = fs::file_size(t.path / "s3.dcm");
    cut(t.path / "s3.dcm", full - 40);
    cut(t.path / "s2.dcm", 200);
    std::ofstream(t.path / "empty.dcm").close();
    std::ofstream(t.path / "notes.txt") << "not a DICOM file\n";
    const auto r = scanSeries(t.path);
    EXPECT_EQ(r.filesSeen, 6);
    EXPECT_GE(r.skippedFiles, 3);  // s2 (header cut), empty.dcm, notes.txt
    for (const auto& s : r.skipped) EXPECT_FALSE(s.reason.empty()) << s.path;
    const SeriesInfo* s = volumeIn(r);
    ASSERT_NE(s, nullptr);
    if (s->slices == 3) {
        // s3's header survived: loading it names the file and the byte counts.
        const std::string e = loadError(*s);
        EXPECT_NE(e.find("s3.dcm"), std::string::npos) << e;
    } else {
        EXPECT_EQ(s->slices, 2);
    }
}

TEST(Malformed, WrongVrForRows) {
    TempDir t;
    // Rows written as LO text "eight": no integer value; the file is listed, loading refuses it.
    writeSlice(t.path / "a.dcm", 0, 1, [](DcmDataset& d) {
        d.findAndDeleteElement(DCM_Rows);
        auto* e = new DcmLongString(DcmTag(DCM_Rows, EVR_LO));
        e->putString("eight");
        d.insert(e, true);
    });
    const auto r = scanSeries(t.path);
    ASSERT_EQ(r.series.size(), 1u);
    EXPECT_TRUE(anyContains(r.series.front().warnings, "Rows (0028,0010) has VR LO")) << r.series.front().warnings.size();
    EXPECT_NE(loadError(r.series.front()).find("Rows×Columns"), std::string::npos);
}

TEST(Malformed, WrongVrButReadableIntegerIsAccepted) {
    TempDir t;
    writeSlice(t.path / "a.dcm", 0, 1, [](DcmDataset& d) {
        d.findAndDeleteElement(DCM_Rows);
        auto* e = new DcmLongString(DcmTag(DCM_Rows, EVR_LO));
        e->putString("8");
        d.insert(e, true);
    });
    const auto r = scanSeries(t.path);
    ASSERT_EQ(r.series.size(), 1u);
    EXPECT_EQ(loadSeries(r.series.front()).volume.dims[1], 8);
}

TEST(Malformed, MissingPositionInAStackIsRefusedNamingTheFile) {
    TempDir t;
    writeStack(t.path, 3, [](DcmDataset& d, int k) {
        if (k == 1) d.findAndDeleteElement(DCM_ImagePositionPatient);
    });
    const auto r = scanSeries(t.path);
    const SeriesInfo* s = volumeIn(r);
    ASSERT_NE(s, nullptr);
    EXPECT_TRUE(anyContains(s->warnings, "cannot be stacked"));
    const std::string e = loadError(*s);
    EXPECT_NE(e.find("s1.dcm"), std::string::npos) << e;
    EXPECT_NE(e.find("ImagePositionPatient"), std::string::npos) << e;
}

TEST(Malformed, MissingOrientationOnASingleSliceLoadsWithIdentity) {
    TempDir t;
    writeSlice(t.path / "a.dcm", 5, 1, [](DcmDataset& d) { d.findAndDeleteElement(DCM_ImageOrientationPatient); });
    const auto r = scanSeries(t.path);
    ASSERT_EQ(r.series.size(), 1u);
    EXPECT_TRUE(anyContains(r.series.front().warnings, "identity geometry assumed"));
    const auto v = loadSeries(r.series.front()).volume;
    EXPECT_EQ(v.axis[2], (std::array<double, 3>{0, 0, 1}));
}

TEST(Malformed, RowsColumnsDisagreeWithPixelDataLength) {
    TempDir t;
    writeStack(t.path, 2, [](DcmDataset& d, int) {
        d.putAndInsertUint16(DCM_Rows, 16);
        d.putAndInsertUint16(DCM_Columns, 16);
    });
    const auto r = scanSeries(t.path);
    const SeriesInfo* s = volumeIn(r);
    ASSERT_NE(s, nullptr);
    EXPECT_TRUE(anyContains(s->warnings, "PixelData has 128 bytes"));
    const std::string e = loadError(*s);
    EXPECT_NE(e.find("PixelData has 128 bytes"), std::string::npos) << e;
    EXPECT_NE(e.find("needs 512"), std::string::npos) << e;
}

TEST(Malformed, ZeroSpacingIsSplitOrRefusedNeverDividedBy) {
    TempDir t;
    // Two different instances at one position, and a zero PixelSpacing.
    writeStack(t.path, 2, [](DcmDataset& d, int) {
        d.putAndInsertString(DCM_ImagePositionPatient, "0\\0\\0");
        d.putAndInsertString(DCM_PixelSpacing, "0\\0");
    });
    const auto r = scanSeries(t.path);
    ASSERT_EQ(r.series.size(), 2u) << "repeated positions make two stacks";
    for (const auto& s : r.series) {
        EXPECT_NE(s.splitReason.find("repeated positions"), std::string::npos);
        EXPECT_TRUE(anyContains(s.warnings, "is not positive: 1 mm assumed"));
        const auto v = loadSeries(s).volume;
        EXPECT_DOUBLE_EQ(v.spacing_mm[0], 1.0);
    }
}

TEST(Malformed, NanInDecimalStrings) {
    TempDir t;
    writeStack(t.path, 3, [](DcmDataset& d, int k) {
        if (k == 0) d.putAndInsertString(DCM_ImagePositionPatient, "NaN\\0\\0");
        if (k == 1) d.putAndInsertString(DCM_RescaleSlope, "inf");
    });
    const auto r = scanSeries(t.path);
    const SeriesInfo* s = volumeIn(r);
    ASSERT_NE(s, nullptr);
    EXPECT_TRUE(anyContains(s->warnings, "ImagePositionPatient (0020,0032) value 1 is not finite"));
    EXPECT_TRUE(anyContains(s->warnings, "RescaleSlope (0028,1053) value 1 is not finite"));
    EXPECT_NE(loadError(*s).find("s0.dcm"), std::string::npos);
}

TEST(Malformed, DicomdirPointingOutsideItsRootIsRefused) {
    TempDir t;
    const fs::path media = t.path / "media", outside = t.path / "outside";
    fs::create_directories(media / "IMG");
    fs::create_directories(outside);
    writeSlice(media / "IMG" / "A", 0, 1);
    writeSlice(outside / "secret.dcm", 2, 2);
    DcmFileFormat ff;
    ff.getMetaInfo()->putAndInsertString(DCM_MediaStorageSOPClassUID, UID_MediaStorageDirectoryStorage);
    DcmDataset* ds = ff.getDataset();
    for (const char* id : {"IMG\\A", "..\\outside\\secret.dcm", "/etc/passwd"}) {
        DcmItem* item = nullptr;
        ASSERT_TRUE(ds->findOrCreateSequenceItem(DCM_DirectoryRecordSequence, item, -2).good());
        item->putAndInsertString(DCM_DirectoryRecordType, "IMAGE");
        item->putAndInsertString(DCM_ReferencedFileID, id);
    }
    ASSERT_TRUE(ff.saveFile((media / "DICOMDIR").c_str(), EXS_LittleEndianExplicit).good());
    const auto r = scanSeries(media / "DICOMDIR");
    EXPECT_EQ(r.filesSeen, 1);
    ASSERT_EQ(r.series.size(), 1u);
    EXPECT_EQ(r.series.front().slices, 1);
    EXPECT_EQ(r.series.front().frames.front().path.find("outside"), std::string::npos);
    EXPECT_TRUE(anyContains(r.warnings, "'..\\outside\\secret.dcm' points outside the media root"));
    EXPECT_TRUE(anyContains(r.warnings, "'/etc/passwd' points outside the media root"));
}

TEST(Malformed, AbsurdHeaderSizeRefusedWithTheFigure) {
    TempDir t;
    writeSlice(t.path / "huge.dcm", 0, 1, [](DcmDataset& d) {
        d.putAndInsertUint16(DCM_Rows, 65535);
        d.putAndInsertUint16(DCM_Columns, 65535);
        d.putAndInsertString(DCM_NumberOfFrames, "10000");
    });
    const auto r = scanSeries(t.path);
    ASSERT_EQ(r.series.size(), 1u);
    const auto& s = r.series.front();
    EXPECT_EQ(s.slices, 10000);
    const std::string e = loadError(s);
    EXPECT_NE(e.find("65535×65535×10000"), std::string::npos) << e;
    EXPECT_NE(e.find("42948362250000 voxels"), std::string::npos) << e;
}

TEST(Malformed, PaddingValueAndMonochrome1) {
    TempDir t;
    writeStack(t.path, 2, [](DcmDataset& d, int) {
        d.putAndInsertSint16(DCM_PixelPaddingValue, -1000);  // the first pixel of slice 0
        d.putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME1");
    });
    const auto r = scanSeries(t.path);
    const auto lv = loadSeries(*volumeIn(r));
    ASSERT_TRUE(lv.volume.padding.has_value());
    EXPECT_FLOAT_EQ(*lv.volume.padding, -1000);
    EXPECT_TRUE(lv.volume.isPadding(lv.volume.at(0, 0, 0)));
    EXPECT_FLOAT_EQ(lv.volume.at(1, 0, 0), -999);  // CT: HU are not inverted by MONOCHROME1
    EXPECT_GT(lv.report.huMin, -1000);             // padding stays out of the range
    EXPECT_TRUE(anyContains(lv.report.warnings, "MONOCHROME1"));
}

TEST(Malformed, PerFileRescaleAndMissingSliceResampled) {
    TempDir t;
    // Slices at 0, 2, 4, 8 mm (6 missing), intercept differing in slice 3.
    for (int k : {0, 1, 2, 4})
        writeSlice(t.path / sliceName(k), 2.0 * k, k, [&](DcmDataset& d) {
            if (k == 4) d.putAndInsertString(DCM_RescaleIntercept, "-24");
        });
    const auto r = scanSeries(t.path);
    const SeriesInfo* s = volumeIn(r);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->geometry.missingSlices, 1);
    EXPECT_TRUE(anyContains(s->warnings, "1 missing slice"));
    const auto lv = loadSeries(*s);
    EXPECT_TRUE(lv.report.resampled);
    ASSERT_EQ(lv.volume.dims[2], 5);
    // Voxel 0 of slice k: 100k − 1000 (+ intercept −24 for k = 4); the missing slice 3 is the mean.
    EXPECT_FLOAT_EQ(lv.volume.at(0, 0, 2), -800);
    EXPECT_FLOAT_EQ(lv.volume.at(0, 0, 4), -624);
    EXPECT_FLOAT_EQ(lv.volume.at(0, 0, 3), (-800.0f + -624.0f) / 2);
}

// Text attributes in the declared character set come out as UTF-8 (PS3.5 §6.1); the examples are
// PS3.5 Annexes H (Japanese), I (Korean) and J (Chinese).
struct CharsetCase {
    const char* charset;
    const char* stored;  // the bytes of PatientName as the writer stored them
    const char* utf8;    // what a reader must see
    const char* storedLo = nullptr;  // SeriesDescription (LO) where it differs: '^' resets no designation in LO
    const char* utf8Lo = nullptr;
};

ScanReport scanOneSeriesWithText(const fs::path& dir, const CharsetCase& c) {
    writeStack(dir, 3, [&](DcmDataset& d, int) {
        if (*c.charset) d.putAndInsertString(DCM_SpecificCharacterSet, c.charset);
        d.putAndInsertString(DCM_SeriesDescription, c.storedLo ? c.storedLo : c.stored);
        d.putAndInsertString(DCM_PatientName, c.stored);
    });
    return scanSeries(dir);
}

TEST(Malformed, TextIsDecodedThroughItsDeclaredCharacterSet) {
    const CharsetCase cases[] = {
        {"ISO_IR 100", "Sch\xE4" "del nativ", "Schädel nativ"},
        {"ISO_IR 192", "Schädel nativ", "Schädel nativ"},
        {"\\ISO 2022 IR 87", "Yamada^Tarou=\033$B;3ED\033(B^\033$BB@O:\033(B", "Yamada^Tarou=山田^太郎"},
        {"\\ISO 2022 IR 149", "Hong^Gildong=\033$)C\xFB\xF3^\033$)C\xD1\xCE\xD4\xD7", "Hong^Gildong=洪^吉洞"},
        {"GB18030", "Wang^XiaoDong=\xCD\xF5^\xD0\xA1\xB6\xAB", "Wang^XiaoDong=王^小东"},
        {"\\ISO 2022 IR 58", "Zhang^XiaoDong=\033$)A\xD5\xC5^\033$)A\xD0\xA1\xB6\xAB", "Zhang^XiaoDong=张^小东",
         "\033$)A\xD5\xC5\xD0\xA1\xB6\xAB CT", "张小东 CT"},
        {"ISO 2022 IR 13\\ISO 2022 IR 87", "\xD4\xCF\xC0\xDE^\xC0\xDB\xB3=\033$B;3ED\033(J^\033$BB@O:\033(J",
         "ﾔﾏﾀﾞ^ﾀﾛｳ=山田^太郎"},
    };
    for (const auto& c : cases) {
        TempDir t;
        const auto r = scanOneSeriesWithText(t.path, c);
        ASSERT_EQ(r.series.size(), 1u) << c.charset;
        EXPECT_EQ(r.series.front().description, c.utf8Lo ? c.utf8Lo : c.utf8) << c.charset;
        EXPECT_EQ(r.series.front().patientName, c.utf8) << c.charset;
        EXPECT_FALSE(anyContains(r.series.front().warnings, "SpecificCharacterSet")) << c.charset;
    }
}

TEST(Malformed, UndecodableTextIsWarnedAndNeverInvalidUtf8) {
    {
        TempDir t;  // a character set nobody defines: warned, the bad byte replaced
        const auto r = scanOneSeriesWithText(t.path, {"ISO_IR 999", "Sch\xE4" "del", ""});
        ASSERT_EQ(r.series.size(), 1u);
        EXPECT_EQ(r.series.front().description, "Sch\xEF\xBF\xBD" "del");
        EXPECT_TRUE(anyContains(r.series.front().warnings, "SpecificCharacterSet 'ISO_IR 999' could not be decoded"));
    }
    {
        TempDir t;  // none declared (the default repertoire) but Latin-1 bytes stored
        const auto r = scanOneSeriesWithText(t.path, {"", "Sch\xE4" "del", ""});
        ASSERT_EQ(r.series.size(), 1u);
        EXPECT_EQ(r.series.front().description, "Sch\xEF\xBF\xBD" "del");
    }
}

TEST(Malformed, ASliceClaimingAHugeSizeIsRefusedBeforeAllocatingAndIsNotTheDefault) {
    TempDir t;
    // One slice of five with Rows/Columns corrupted to 46000: its 128 bytes of PixelData cannot
    // hold what it claims (4 232 000 000 bytes).
    writeStack(t.path, 5, [](DcmDataset& d, int k) {
        if (k == 2) {
            d.putAndInsertUint16(DCM_Rows, 46000);
            d.putAndInsertUint16(DCM_Columns, 46000);
        }
    });
    const auto r = scanSeries(t.path);
    ASSERT_EQ(r.series.size(), 2u);
    const SeriesInfo* pick = defaultSeries(r);
    ASSERT_NE(pick, nullptr);
    EXPECT_EQ(pick->dims[0], 8);
    EXPECT_EQ(pick->slices, 4);
    for (const auto& s : r.series)
        if (s.dims[0] == 46000) {
            const std::string e = loadError(s);  // refused from the header: no 8 GB allocation first
            EXPECT_NE(e.find("s2.dcm' PixelData has 128 bytes"), std::string::npos) << e;
            EXPECT_NE(e.find("needs 4232000000"), std::string::npos) << e;
        }
}

TEST(Malformed, DefaultSeriesPrefersAnIntactCtVolume) {
    TempDir t;
    fs::create_directories(t.path / "ct");
    fs::create_directories(t.path / "mr");
    writeStack(t.path / "ct", 3);
    // An MR volume of the same size beside it: the CT volume is what a reader means.
    writeStack(t.path / "mr", 3, [](DcmDataset& d, int k) {
        d.putAndInsertString(DCM_Modality, "MR");
        d.putAndInsertString(DCM_SeriesInstanceUID, "2.25.5566");
        d.putAndInsertString(DCM_SOPInstanceUID, ("2.25.556677" + std::to_string(k)).c_str());
    });
    const auto r = scanSeries(t.path);
    const SeriesInfo* pick = defaultSeries(r);
    ASSERT_NE(pick, nullptr);
    EXPECT_EQ(pick->modality, "CT");
    EXPECT_EQ(pick->kind, "volume");
    EXPECT_EQ(defaultSeries(ScanReport{}), nullptr);
}

}  // namespace
}  // namespace hdrvr::dicom
