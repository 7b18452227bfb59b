#pragma once
// What the scanner reads from one DICOM file (or one frame of a multi-frame file) without touching the
// pixel data: identity of the series/stack, geometry in LPS mm, and the stored-value → HU mapping.
// Standard library only, so grouping and assembly can be tested and fuzzed without DCMTK.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr::dicom {

struct FrameHeader {
    std::string path;          // file the frame lives in
    int frame = 0;             // 0-based frame number inside that file
    int framesInFile = 1;      // NumberOfFrames of the file
    std::string sopInstanceUid, sopClassUid, studyUid, seriesUid, modality, description, imageType, transferSyntax;
    std::string patientName, patientId;  // PHI: shown only on request (hdrvr import --show-phi)
    int seriesNumber = 0, instanceNumber = 0, acquisitionNumber = 0, temporalPosition = 0;
    int rows = 0, columns = 0;
    int bitsAllocated = 0, bitsStored = 0, highBit = 0, pixelRepresentation = 0, samplesPerPixel = 1;
    std::string photometric;
    std::optional<std::array<double, 3>> position;     // ImagePositionPatient, mm (LPS)
    std::optional<std::array<double, 6>> orientation;  // ImageOrientationPatient: row then column cosines
    std::optional<std::array<double, 2>> pixelSpacing; // PixelSpacing: between rows, between columns (mm)
    std::optional<double> sliceThickness;              // mm; never used for spacing, reported only
    std::optional<double> gantryTilt;                  // GantryDetectorTilt (0018,1120), degrees
    double rescaleSlope = 1, rescaleIntercept = 0;     // stored → HU (or modality units), per frame
    std::optional<double> pixelPadding;                // PixelPaddingValue, in stored units
    bool hasPixelData = false;
    unsigned long long pixelDataBytes = 0;             // native PixelData length; 0 when encapsulated
    bool encapsulated = false;
    std::vector<std::string> warnings;                 // field-level problems (NaN in DS, wrong VR, …)

    bool isLocalizer() const;         // ImageType contains LOCALIZER (scout / topogram)
    bool isSecondaryCapture() const;  // SC SOP class or ImageType SCREEN SAVE (screenshots, exam summaries)
    // Bytes the pixel data needs for all frames at Rows×Columns×SamplesPerPixel×BitsAllocated.
    unsigned long long expectedPixelBytes() const;
};

// The transfer syntax UID and its name ("1.2.840.10008.1.2.4.90 (JPEG 2000 Lossless Only)").
std::string transferSyntaxName(const std::string& uid);
bool isJpeg2000(const std::string& transferSyntaxUid);

}  // namespace hdrvr::dicom
