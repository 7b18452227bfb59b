// Pixel decoding of single files: every codec case against the shared md5 table, BitsStored
// masking and sign extension, and the JPEG 2000 refusal.
#include "dicom/dcmtk_io.h"
#include "dicom/series_scanner.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "support/dicom_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <set>
#include <sstream>

namespace hdrvr::dicom {
namespace {

using test::sharedData;

TEST(StoredValue, MaskAndSignExtendTable) {
    struct Row { unsigned long long word; int stored, high, rep; long long expected; };
    const Row rows[] = {
        {0x0F0F, 12, 11, 0, 0x0F0F},   // unsigned 12-bit: 3855
        {0xFFFF, 12, 11, 0, 0x0FFF},   // top 4 bits are garbage: masked to 4095
        {0x0F0F, 12, 11, 1, -241},     // signed 12-bit: bit 11 set → negative
        {0xFFFF, 12, 11, 1, -1},
        {0x07FF, 12, 11, 1, 2047},     // largest positive 12-bit
        {0x0800, 12, 11, 1, -2048},    // most negative 12-bit
        {0x8000, 16, 15, 1, -32768},
        {0x7FFF, 16, 15, 1, 32767},
        {0x0000, 12, 11, 1, 0},
        {0xABCD, 8, 15, 0, 0xAB},      // HighBit 15 with 8 bits stored: the top byte
        {0xFF, 8, 7, 1, -1},
    };
    for (const auto& r : rows)
        EXPECT_EQ(storedValue(r.word, r.stored, r.high, r.rep), r.expected)
            << std::hex << "word 0x" << r.word << std::dec << " stored " << r.stored << " high " << r.high << " rep " << r.rep;
}

TEST(ReadStoredPixels, CodecSinglesMatchTheMd5Table) {
    std::ifstream table(sharedData() + "/ct_codec_single_and_multiframe/ref/pixeldata_md5_dcmtk_decoded.txt");
    ASSERT_TRUE(table) << "md5 table missing";
    std::string line;
    int checked = 0;
    while (std::getline(table, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream in(line);
        std::string md5, rel;
        in >> md5 >> rel;
        SCOPED_TRACE(rel);
        const auto px = readStoredPixels(sharedData() + "/ct_codec_single_and_multiframe/" + rel);
        EXPECT_EQ(test::md5(px.bytes), md5);
        ++checked;
    }
    EXPECT_EQ(checked, 17);
}

TEST(ReadStoredPixels, PydicomTransferSyntaxesDecodeAlike) {
    // MR_small in five lossless encodings: identical stored values.
    const auto ref = readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/MR_small.dcm");
    for (const char* f : {"MR_small_implicit.dcm", "MR_small_bigendian.dcm", "MR_small_expb.dcm", "MR_small_RLE.dcm",
                          "MR_small_jpeg_ls_lossless.dcm"}) {
        SCOPED_TRACE(f);
        const auto px = readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/" + f);
        EXPECT_EQ(px.rows, ref.rows);
        EXPECT_TRUE(px.bytes == ref.bytes);
    }
    // 32-bit RT Dose: implicit LE, RLE (stored all-UN by gdcmconv) and explicit big endian alike.
    const auto dose = readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/rtdose.dcm");
    EXPECT_EQ(dose.bitsAllocated, 32);
    EXPECT_TRUE(readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/rtdose_rle.dcm").bytes == dose.bytes);
    EXPECT_TRUE(readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/rtdose_expb.dcm").bytes == dose.bytes);
    // Deflate and 12-bit lossy JPEG decode too.
    EXPECT_GT(readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/image_dfl.dcm").bytes.size(), 0u);
    EXPECT_GT(readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/JPEG-lossy.dcm").bytes.size(), 0u);
}

TEST(SeriesScanner, AllUnDatasetIsReadThroughTheDictionary) {
    // gdcmconv wrote rtdose_rle.dcm with every element as UN: the scanner reads it like rtdose.dcm.
    const auto a = scanSeries(sharedData() + "/pydicom_transfer_syntax_singles/rtdose.dcm");
    const auto b = scanSeries(sharedData() + "/pydicom_transfer_syntax_singles/rtdose_rle.dcm");
    ASSERT_EQ(a.series.size(), 1u);
    ASSERT_EQ(b.series.size(), 1u);
    EXPECT_EQ(b.series[0].modality, "RTDOSE");
    EXPECT_EQ(b.series[0].uid, a.series[0].uid);
    EXPECT_EQ(b.series[0].dims, a.series[0].dims);
    EXPECT_EQ(b.series[0].spacing_mm, a.series[0].spacing_mm);
    const auto va = loadSeries(a.series[0]).volume, vb = loadSeries(b.series[0]).volume;
    EXPECT_TRUE(va.hu == vb.hu);
    EXPECT_EQ(va.origin_mm, vb.origin_mm);
}

TEST(ReadStoredPixels, Jpeg2000DecodesThroughOpenJpeg) {
    // pydicom's MR_small_jp2klossless is MR_small in J2K lossless (.90): identical stored values.
    const auto ref = readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/MR_small.dcm");
    const auto j2k = readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/MR_small_jp2klossless.dcm");
    EXPECT_EQ(j2k.transferSyntax, "1.2.840.10008.1.2.4.90");
    ASSERT_EQ(j2k.bytes.size(), ref.bytes.size());
    EXPECT_TRUE(j2k.bytes == ref.bytes);
    // JPEG2000.dcm (.91): decodes to its header's size.
    const auto lossy = readStoredPixels(sharedData() + "/pydicom_transfer_syntax_singles/JPEG2000.dcm");
    EXPECT_EQ(lossy.transferSyntax, "1.2.840.10008.1.2.4.91");
    EXPECT_EQ(lossy.bytes.size(), static_cast<size_t>(lossy.rows) * lossy.columns * lossy.frames * (lossy.bitsAllocated / 8));
}

TEST(ReadStoredPixels, UndecodableJpeg2000NamesTheFileAndFrame) {
    // A codestream cut short: the error names the file and says what failed.
    const auto src = sharedData() + "/pydicom_transfer_syntax_singles/MR_small_jp2klossless.dcm";
    const auto tmp = std::filesystem::temp_directory_path() / ("hdrvr-j2k-cut-" + std::to_string(::getpid()) + ".dcm");
    std::filesystem::copy_file(src, tmp, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(tmp, std::filesystem::file_size(tmp) - 2000);
    try {
        readStoredPixels(tmp);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(tmp.filename().string()), std::string::npos) << e.what();
    }
    std::filesystem::remove(tmp);
}

TEST(ReadStoredPixels, TruncatedFileGivesAClearError) {
    const auto path = sharedData() + "/pydicom_transfer_syntax_singles/MR_truncated.dcm";
    try {
        readStoredPixels(path);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("MR_truncated.dcm"), std::string::npos) << e.what();
    }
}

// dcm_qa_12bit: unsigned 12-bit must be masked (0xFFFF stripes → 4095), signed 12-bit sign-extended
// from HighBit 11 (0x0F0F → −241). The set of values equals dcm2niix's reference NIfTI.
TEST(VolumeLoader, TwelveBitSignedAndUnsignedMatchDcm2niix) {
    struct Case { const char* file; const char* ref; };
    for (const Case c : {Case{"12bitUnsigned.dcm", "2.nii"}, Case{"12bitUnsigned_0x0F0F.dcm", "3.nii"}, Case{"12bitSigned_0x0F0F.dcm", "4.nii"}}) {
        SCOPED_TRACE(c.file);
        const auto scan = scanSeries(sharedData() + "/mr_12bit_signed_unsigned/In/" + c.file);
        ASSERT_EQ(scan.series.size(), 1u);
        const auto v = loadSeries(scan.series.front()).volume;
        const auto ref = test::readNifti(sharedData() + "/mr_12bit_signed_unsigned/Ref/" + c.ref);
        const std::set<float> ours(v.hu.begin(), v.hu.end()), theirs(ref.values.begin(), ref.values.end());
        EXPECT_EQ(*ours.begin(), *theirs.begin());
        EXPECT_EQ(*ours.rbegin(), *theirs.rbegin());
        EXPECT_TRUE(ours == theirs) << ours.size() << " distinct values vs " << theirs.size();
    }
}

TEST(VolumeLoader, EnhancedCtFramesEveryLosslessCodecGivesTheSameHu) {
    const std::string dir = sharedData() + "/ct_codec_single_and_multiframe/CT0012_enhanced_ct_2frames/";
    const auto load = [&](const std::string& f) {
        const auto scan = scanSeries(dir + f);
        EXPECT_EQ(scan.series.size(), 1u);
        return loadSeries(scan.series.front());
    };
    const auto ref = load("CT0012.explicit_little_endian.dcm");
    EXPECT_EQ(ref.volume.dims, (std::array<int, 3>{512, 512, 2}));
    EXPECT_NEAR(ref.volume.spacing_mm[2], 10.0, 0.001);
    EXPECT_GE(ref.report.huMin, -1024.0f);  // unsigned 16-bit, intercept −1024
    for (const char* f : {"CT0012.fragmented_no_bot_jpeg_lossless.57.dcm", "CT0012.fragmented_no_bot_jpeg_lossless.70.dcm",
                          "CT0012.fragmented_no_bot_jpeg_ls.80.dcm", "CT0012.not_fragmented_bot_jpeg_ls.80.dcm",
                          "CT0012.not_fragmented_no_bot_jpeg_ls.80.dcm", "CT0012.not_fragmented_bot_rle.dcm",
                          "CT0012.not_fragmented_no_bot_rle.dcm"}) {
        SCOPED_TRACE(f);
        EXPECT_TRUE(load(f).volume.hu == ref.volume.hu);
    }
}

}  // namespace
}  // namespace hdrvr::dicom
