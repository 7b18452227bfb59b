#include "dicom/dicom_header.h"

namespace hdrvr::dicom {

namespace {
bool hasToken(const std::string& multiValue, const std::string& token) {
    size_t b = 0;
    while (b <= multiValue.size()) {
        const size_t e = std::min(multiValue.find('\\', b), multiValue.size());
        std::string v = multiValue.substr(b, e - b);
        while (!v.empty() && v.back() == ' ') v.pop_back();
        while (!v.empty() && v.front() == ' ') v.erase(v.begin());
        if (v == token) return true;
        b = e + 1;
    }
    return false;
}
}  // namespace

bool FrameHeader::isLocalizer() const { return hasToken(imageType, "LOCALIZER"); }

bool FrameHeader::isSecondaryCapture() const {
    // PS3.4 B.5: Secondary Capture Image Storage and the multi-frame SC classes share this root.
    // DERIVED\SECONDARY alone is not enough: CT reformats (MPR) carry it and are real volumes.
    return sopClassUid.rfind("1.2.840.10008.5.1.4.1.1.7", 0) == 0 || hasToken(imageType, "SCREEN SAVE") ||
           hasToken(imageType, "SCREENSHOT");
}

unsigned long long FrameHeader::expectedPixelBytes() const {
    return static_cast<unsigned long long>(rows < 0 ? 0 : rows) * static_cast<unsigned long long>(columns < 0 ? 0 : columns) *
           static_cast<unsigned long long>(framesInFile) * static_cast<unsigned long long>(samplesPerPixel < 1 ? 1 : samplesPerPixel) *
           static_cast<unsigned long long>(bitsAllocated < 0 ? 0 : bitsAllocated) / 8;
}

}  // namespace hdrvr::dicom
