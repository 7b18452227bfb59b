#pragma once
// A rendering as DICOM, for the archive: a Secondary Capture Image (SOP class
// 1.2.840.10008.5.1.4.1.1.7, PS3.3 A.8.1) in the study of the series it was rendered from, in a
// new series of its own. The modules (PS3.3 A.8.1.3):
//   Patient, General Study, Patient Study  copied from an instance of the source series, so the
//                                          archive files the image with its study;
//   General Series                         new SeriesInstanceUID, Modality OT, SeriesNumber,
//                                          SeriesDescription (the render parameters, VR LO ≤ 64);
//   General Equipment, SC Equipment        ConversionType WSD (workstation), hdrvr and its version;
//   General Image                          ImageType DERIVED\SECONDARY, the full render parameters
//                                          in ImageComments and DerivationDescription;
//   Image Pixel                            8-bit RGB, pixel-interleaved;
//   SC Image, SOP Common                   date and time of the capture, new SOPInstanceUID.
// No private attributes. Written as Explicit VR Little Endian, atomically.
//
// The pixels are the 8-bit image a standard display shows (the tone-mapped preview); an archive's
// viewers have no way to show the HDR drive images (backlight + panel, PQ codes), which only mean
// something on the display they were made for.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr::dicom {

inline constexpr const char* kSecondaryCaptureSopClass = "1.2.840.10008.5.1.4.1.1.7";

// What a rendering was made with, as the series description names it.
struct RenderParameters {
    std::string op;           // operator ("dvr", "max-value", …)
    std::string tf;           // TF preset name, or "ramp", "auto", "focus-context"
    std::string profile;      // display profile name
    int jndBudget = 0;        // the display's JND steps the rendering may use
    double exposureStops = 0; // the tone map's exposure, f-stops
};

// The series description: "hdrvr OP TF PROFILE NJND ±Estops", shortened to the 64 characters of VR
// LO by cutting the TF and profile names (each keeps at least its first 12 characters) — the full
// names are in renderParameterText.
std::string secondaryCaptureSeriesDescription(const RenderParameters& p);
// "operator dvr; tf ct-bone; display profile hdr-projector-2700; JND budget 720; exposure +0 stops".
std::string renderParameterText(const RenderParameters& p);

struct SecondaryCaptureInput {
    // An instance of the source series: its Patient, General Study and Patient Study modules (and
    // SpecificCharacterSet) are copied. Only its header is read.
    std::filesystem::path sourceInstance;
    RenderParameters parameters;
    std::string softwareVersion;  // SC Equipment's SecondaryCaptureDeviceSoftwareVersions
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  // width·height·3, row-major, the top row first, R G B per pixel
};

struct SecondaryCaptureUids {
    std::string studyInstanceUid;  // the source's
    std::string seriesInstanceUid, sopInstanceUid;  // new
    int seriesNumber = 0;
};

// Writes `in` as a Secondary Capture Image to `out` (atomically: the file is whole or absent). The
// series number is the source's plus 1000, so that the capture sorts after what it was made from.
// Throws InputError when the source instance cannot be read or has no StudyInstanceUID, or the image
// is empty or its size does not match; OutputError when the file cannot be written.
SecondaryCaptureUids writeSecondaryCapture(const SecondaryCaptureInput& in, const std::filesystem::path& out);

}  // namespace hdrvr::dicom
