#include "dicom/secondary_capture.h"

#include "core/error.h"
#include "dicom/dicom_file_writer.h"
#include "dicom/uid.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hdrvr::dicom {
namespace {

constexpr size_t kLoMax = 64;    // VR LO, PS3.5 §6.2
constexpr size_t kStMax = 1024;  // VR ST

std::string stopsText(double stops) {
    char b[32];
    // Quarter stops (the viewer's step) exactly: two decimals, trailing zeros dropped.
    std::snprintf(b, sizeof b, "%+.2f", std::isfinite(stops) ? stops : 0.0);
    std::string s = b;
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
}

// The modules copied from the source (PS3.3 C.7.1.1 Patient, C.7.2.1 General Study, C.7.2.2 Patient
// Study) with their type: 2 must be present (empty when the source lacks it), 3 only when the source
// has it. StudyInstanceUID (type 1) is checked apart.
struct Copied {
    DcmTagKey tag;
    int type;
};
const Copied kCopied[] = {
    {DCM_SpecificCharacterSet, 3},
    // Patient
    {DCM_PatientName, 2},
    {DCM_PatientID, 2},
    {DCM_IssuerOfPatientID, 3},
    {DCM_IssuerOfPatientIDQualifiersSequence, 3},
    {DCM_PatientBirthDate, 2},
    {DCM_PatientBirthTime, 3},
    {DCM_PatientSex, 2},
    {DCM_OtherPatientIDsSequence, 3},
    {DCM_EthnicGroup, 3},
    {DCM_PatientComments, 3},
    {DCM_PatientIdentityRemoved, 3},
    {DCM_DeidentificationMethod, 3},
    // General Study
    {DCM_StudyDate, 2},
    {DCM_StudyTime, 2},
    {DCM_ReferringPhysicianName, 2},
    {DCM_StudyID, 2},
    {DCM_AccessionNumber, 2},
    {DCM_IssuerOfAccessionNumberSequence, 3},
    {DCM_StudyDescription, 3},
    // Patient Study
    {DCM_PatientAge, 3},
    {DCM_PatientSize, 3},
    {DCM_PatientWeight, 3},
    // General Series: the body part rendered is the source's (and, an unpaired one such as the head,
    // tells a validator that Laterality, type 2C, is not required).
    {DCM_BodyPartExamined, 3},
};

}  // namespace

std::string renderParameterText(const RenderParameters& p) {
    return "operator " + p.op + "; tf " + p.tf + "; display profile " + p.profile + "; JND budget " + std::to_string(p.jndBudget) +
           "; exposure " + stopsText(p.exposureStops) + " stops";
}

std::string secondaryCaptureSeriesDescription(const RenderParameters& p) {
    std::string tf = p.tf, profile = p.profile;
    const auto text = [&] {
        return "hdrvr " + p.op + " " + tf + " " + profile + " " + std::to_string(p.jndBudget) + "JND " + stopsText(p.exposureStops) +
               "EV";
    };
    // Shorten the longer of the two names a character at a time down to 12 each, then cut the end.
    while (text().size() > kLoMax && (tf.size() > 12 || profile.size() > 12)) {
        std::string& longer = tf.size() >= profile.size() ? tf : profile;
        longer.pop_back();
    }
    std::string s = text();
    if (s.size() > kLoMax) s.resize(kLoMax);
    return s;
}

SecondaryCaptureUids writeSecondaryCapture(const SecondaryCaptureInput& in, const std::filesystem::path& out) {
    if (in.width <= 0 || in.height <= 0 || in.width > 65535 || in.height > 65535)
        throw InputError("secondary capture: image size " + std::to_string(in.width) + "x" + std::to_string(in.height) +
                         " px; expected 1..65535 each");
    const size_t expected = static_cast<size_t>(in.width) * static_cast<size_t>(in.height) * 3;
    if (in.rgb.size() != expected)
        throw InputError("secondary capture: " + std::to_string(in.rgb.size()) + " bytes of RGB for " + std::to_string(in.width) + "x" +
                         std::to_string(in.height) + " px; expected " + std::to_string(expected));

    // The header is enough: elements longer than 4 KiB (the pixel data) stay on disk.
    DcmFileFormat source;
    const std::string name = in.sourceInstance.string();
    if (OFCondition c = source.loadFile(name.c_str(), EXS_Unknown, EGL_noChange, 4096); c.bad())
        throw InputError("secondary capture: cannot read the source instance '" + name + "': " + c.text());
    DcmDataset* src = source.getDataset();
    OFString studyUid, seriesNumberText;
    if (src->findAndGetOFString(DCM_StudyInstanceUID, studyUid).bad() || studyUid.empty())
        throw InputError("secondary capture: source instance '" + name + "' has no StudyInstanceUID; expected a DICOM image of a study");
    src->findAndGetOFString(DCM_SeriesNumber, seriesNumberText);

    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    for (const Copied& c : kCopied) {
        DcmElement* e = nullptr;
        if (src->findAndGetElement(c.tag, e).good() && e) {
            ds->insert(static_cast<DcmElement*>(e->clone()), true);
        } else if (c.type == 2) {
            ds->insertEmptyElement(c.tag);
        }
    }
    ds->putAndInsertString(DCM_StudyInstanceUID, studyUid.c_str());

    SecondaryCaptureUids uids;
    uids.studyInstanceUid = studyUid.c_str();
    uids.seriesInstanceUid = generateUid();
    uids.sopInstanceUid = generateUid();
    int sourceSeries = 0;
    try {
        sourceSeries = seriesNumberText.empty() ? 0 : std::stoi(seriesNumberText.c_str());
    } catch (const std::exception&) {
        sourceSeries = 0;  // a malformed IS: the capture still gets a number of its own
    }
    uids.seriesNumber = std::clamp(sourceSeries, 0, 1 << 30) + 1000;

    const WriteTime when = writeTimeUtc();
    const std::string parameters = renderParameterText(in.parameters);
    const std::string derivation =
        "hdrvr volume rendering, tone-mapped to 8 bits for a standard display: " + parameters;

    // SOP Common
    ds->putAndInsertString(DCM_SOPClassUID, kSecondaryCaptureSopClass);
    ds->putAndInsertString(DCM_SOPInstanceUID, uids.sopInstanceUid.c_str());
    ds->putAndInsertString(DCM_InstanceCreationDate, when.date.c_str());
    ds->putAndInsertString(DCM_InstanceCreationTime, when.time.c_str());
    ds->putAndInsertString(DCM_TimezoneOffsetFromUTC, "+0000");
    // General Series
    ds->putAndInsertString(DCM_Modality, "OT");
    ds->putAndInsertString(DCM_SeriesInstanceUID, uids.seriesInstanceUid.c_str());
    ds->putAndInsertString(DCM_SeriesNumber, std::to_string(uids.seriesNumber).c_str());
    ds->putAndInsertString(DCM_SeriesDate, when.date.c_str());
    ds->putAndInsertString(DCM_SeriesTime, when.time.c_str());
    ds->putAndInsertString(DCM_SeriesDescription, secondaryCaptureSeriesDescription(in.parameters).c_str());
    // General Equipment, SC Equipment (PS3.3 C.8.6.1: WSD, workstation)
    ds->putAndInsertString(DCM_Manufacturer, "hdrvr");
    ds->putAndInsertString(DCM_ConversionType, "WSD");
    ds->putAndInsertString(DCM_SecondaryCaptureDeviceManufacturer, "hdrvr");
    ds->putAndInsertString(DCM_SecondaryCaptureDeviceManufacturerModelName, "hdrvr");
    if (!in.softwareVersion.empty())
        ds->putAndInsertString(DCM_SecondaryCaptureDeviceSoftwareVersions, in.softwareVersion.substr(0, kLoMax).c_str());
    // General Image
    ds->putAndInsertString(DCM_InstanceNumber, "1");
    ds->putAndInsertString(DCM_PatientOrientation, "");
    ds->putAndInsertString(DCM_ContentDate, when.date.c_str());
    ds->putAndInsertString(DCM_ContentTime, when.time.c_str());
    ds->putAndInsertString(DCM_ImageType, "DERIVED\\SECONDARY");
    ds->putAndInsertString(DCM_DerivationDescription, derivation.substr(0, kStMax).c_str());
    ds->putAndInsertString(DCM_ImageComments, parameters.c_str());
    ds->putAndInsertString(DCM_BurnedInAnnotation, "NO");
    ds->putAndInsertString(DCM_LossyImageCompression, "00");
    // SC Image
    ds->putAndInsertString(DCM_DateOfSecondaryCapture, when.date.c_str());
    ds->putAndInsertString(DCM_TimeOfSecondaryCapture, when.time.c_str());
    // Image Pixel (PS3.3 C.7.6.3): 8-bit RGB, R G B per pixel (PlanarConfiguration 0)
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 3);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "RGB");
    ds->putAndInsertUint16(DCM_PlanarConfiguration, 0);
    ds->putAndInsertUint16(DCM_Rows, static_cast<Uint16>(in.height));
    ds->putAndInsertUint16(DCM_Columns, static_cast<Uint16>(in.width));
    ds->putAndInsertUint16(DCM_BitsAllocated, 8);
    ds->putAndInsertUint16(DCM_BitsStored, 8);
    ds->putAndInsertUint16(DCM_HighBit, 7);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
    ds->putAndInsertUint8Array(DCM_PixelData, in.rgb.data(), static_cast<unsigned long>(in.rgb.size()));

    writeDicomFileAtomically(ff, EXS_LittleEndianExplicit, out);
    return uids;
}

}  // namespace hdrvr::dicom
