// A rendering as a DICOM Secondary Capture: in the source's study (its patient and study attributes
// copied), a new series, the render parameters in the description within VR LO's 64 characters,
// the pixels as given, and dicom3tools' dciodvfy (an independent reading of the PS3.3 module
// tables) finds no error. A source that is no study instance is refused, and nothing is written.
#include "dicom/secondary_capture.h"
#include "core/error.h"
#include "dicom/head_phantom.h"
#include "dicom/uid.h"
#include "support/dciodvfy.h"
#include "support/dicom_files.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace hdrvr::dicom {
namespace {

namespace fs = std::filesystem;

std::string attribute(DcmDataset* ds, const DcmTagKey& tag) {
    OFString v;
    ds->findAndGetOFStringArray(tag, v);
    return v.c_str();
}

fs::path firstDicomFile(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".dcm") return e.path();
    return {};
}

SecondaryCaptureInput gradientCapture(const fs::path& source, int w, int h) {
    SecondaryCaptureInput in;
    in.sourceInstance = source;
    in.parameters = {"dvr", "ct-bone", "hdr-projector-2700", 720, 2};
    in.softwareVersion = "hdrvr test";
    in.width = w;
    in.height = h;
    in.rgb.resize(static_cast<size_t>(w) * h * 3);
    for (size_t i = 0; i < in.rgb.size(); ++i) in.rgb[i] = static_cast<std::uint8_t>((i * 7) % 256);
    return in;
}

TEST(SecondaryCapture, IsInTheSourceStudyANewSeriesAndPassesDciodvfy) {
    ASSERT_TRUE(fs::exists(HDRVR_DCIODVFY)) << "'" << HDRVR_DCIODVFY << "' not found: install dicom3tools (packaging/debian-build-deps.txt)";
    test::TempDir t("hdrvr-sc-test");
    HeadPhantomSpec spec;
    spec.columns = spec.rows = 32;
    spec.slices = 4;
    writeHeadPhantom(t.path / "phantom", spec);
    const fs::path source = firstDicomFile(t.path / "phantom");
    ASSERT_FALSE(source.empty());
    DcmFileFormat src;
    ASSERT_TRUE(src.loadFile(source.c_str()).good());

    const SecondaryCaptureInput in = gradientCapture(source, 5, 3);  // odd sizes: no padding assumed
    const fs::path out = t.path / "sc.dcm";
    const SecondaryCaptureUids uids = writeSecondaryCapture(in, out);

    DcmFileFormat sc;
    ASSERT_TRUE(sc.loadFile(out.c_str()).good());
    DcmDataset* ds = sc.getDataset();
    DcmDataset* s = src.getDataset();
    EXPECT_EQ(attribute(ds, DCM_SOPClassUID), "1.2.840.10008.5.1.4.1.1.7");
    EXPECT_EQ(attribute(ds, DCM_StudyInstanceUID), attribute(s, DCM_StudyInstanceUID));
    EXPECT_EQ(uids.studyInstanceUid, attribute(s, DCM_StudyInstanceUID));
    EXPECT_NE(attribute(ds, DCM_SeriesInstanceUID), attribute(s, DCM_SeriesInstanceUID));
    EXPECT_EQ(attribute(ds, DCM_SeriesInstanceUID), uids.seriesInstanceUid);
    EXPECT_TRUE(isValidUid(uids.seriesInstanceUid));
    EXPECT_EQ(attribute(ds, DCM_SOPInstanceUID), uids.sopInstanceUid);
    for (const DcmTagKey& tag : {DCM_PatientName, DCM_PatientID, DCM_PatientSex, DCM_StudyDate, DCM_StudyTime, DCM_StudyID,
                                 DCM_StudyDescription})
        EXPECT_EQ(attribute(ds, tag), attribute(s, tag)) << DcmTag(tag).getTagName();
    EXPECT_EQ(attribute(ds, DCM_Modality), "OT");
    EXPECT_EQ(attribute(ds, DCM_ConversionType), "WSD");
    EXPECT_EQ(attribute(ds, DCM_SeriesNumber), "1001") << "the source's series number 1 plus 1000";
    EXPECT_EQ(attribute(ds, DCM_SeriesDescription), "hdrvr dvr ct-bone hdr-projector-2700 720JND +2EV");
    EXPECT_EQ(attribute(ds, DCM_ImageComments),
              "operator dvr; tf ct-bone; display profile hdr-projector-2700; JND budget 720; exposure +2 stops");
    EXPECT_EQ(attribute(ds, DCM_PhotometricInterpretation), "RGB");
    const Uint8* px = nullptr;
    unsigned long n = 0;
    ASSERT_TRUE(ds->findAndGetUint8Array(DCM_PixelData, px, &n).good());
    ASSERT_GE(n, in.rgb.size());
    EXPECT_TRUE(std::equal(in.rgb.begin(), in.rgb.end(), px)) << "the pixels as given";

    const auto errors = test::dciodvfyFindings(out, "SCImage");
    std::string all;
    for (const auto& l : errors) all += "\n  " + l;
    EXPECT_TRUE(errors.empty()) << "dciodvfy:" << all;
}

TEST(SecondaryCapture, TheSeriesDescriptionFitsVrLoAndKeepsTheParameters) {
    const struct {
        RenderParameters p;
        std::string expected;
    } rows[] = {
        {{"max-value", "ramp", "lcd-desktop-300", 441, 0}, "hdrvr max-value ramp lcd-desktop-300 441JND +0EV"},
        {{"sum-value", "auto", "pq-1000", 650, -1.5}, "hdrvr sum-value auto pq-1000 650JND -1.5EV"},
        {{"dvr", "custom", "pq-1000", 650, 0.25}, "hdrvr dvr custom pq-1000 650JND +0.25EV"},
        // Long names are cut, the longer first, so the figures stay.
        {{"dvr", "a-very-long-transfer-function-preset-name", "a-very-long-display-profile-name", 1024, 4},
         "hdrvr dvr a-very-long-transfer a-very-long-display- 1024JND +4EV"},
    };
    for (const auto& r : rows) {
        const std::string d = secondaryCaptureSeriesDescription(r.p);
        EXPECT_EQ(d, r.expected);
        EXPECT_LE(d.size(), 64u);
    }
    // Even names that cannot be cut enough leave at most 64 characters.
    const RenderParameters huge{std::string(80, 'o'), std::string(80, 't'), std::string(80, 'p'), 1, 0};
    EXPECT_EQ(secondaryCaptureSeriesDescription(huge).size(), 64u);
}

TEST(SecondaryCapture, ASourceWithoutAStudyOrAWrongImageSizeIsRefusedAndNothingWritten) {
    test::TempDir t("hdrvr-sc-test");
    const fs::path notDicom = t.path / "notes.txt";
    std::ofstream(notDicom) << "not DICOM\n";
    const fs::path out = t.path / "sc.dcm";
    try {
        writeSecondaryCapture(gradientCapture(notDicom, 2, 2), out);
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(notDicom.string()), std::string::npos) << e.what();
    }
    DcmFileFormat noStudy;
    noStudy.getDataset()->putAndInsertString(DCM_SOPClassUID, "1.2.840.10008.5.1.4.1.1.2");
    noStudy.getDataset()->putAndInsertString(DCM_SOPInstanceUID, generateUid().c_str());
    const fs::path bare = t.path / "bare.dcm";
    ASSERT_TRUE(noStudy.saveFile(bare.c_str(), EXS_LittleEndianExplicit).good());
    try {
        writeSecondaryCapture(gradientCapture(bare, 2, 2), out);
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("StudyInstanceUID"), std::string::npos) << e.what();
    }
    SecondaryCaptureInput shortRgb = gradientCapture(bare, 2, 2);
    shortRgb.rgb.pop_back();
    EXPECT_THROW(writeSecondaryCapture(shortRgb, out), InputError);
    EXPECT_THROW(writeSecondaryCapture(gradientCapture(bare, 0, 2), out), InputError);
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace hdrvr::dicom
