#pragma once
// The DCMTK-facing half of src/dicom: header reading and pixel decoding for one file. Nothing here
// throws for a bad file except readStoredPixels; readFrameHeaders reports through its result.
#include "dicom/dicom_header.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace hdrvr::dicom {

// Registers DCMTK's JPEG, JPEG-LS and RLE decoders once per process (thread-safe, idempotent).
void registerDecoders();

struct HeaderRead {
    bool isDicom = false;              // false: not DICOM (or unreadable); see error
    std::string error;                 // why the file was skipped ("" when frames were read)
    std::vector<FrameHeader> frames;   // one per frame; empty for DICOM without pixel data
    bool isDicomdir = false;
};

// Reads one file's headers, stopping short of loading PixelData (values over 4 KiB are not read).
HeaderRead readFrameHeaders(const std::filesystem::path& file);

// The files a DICOMDIR references, resolved against its folder. A ReferencedFileID that is absolute
// or climbs out with ".." is refused: it goes to `refused` with the reason, never into the result.
struct DicomdirFiles {
    std::vector<std::filesystem::path> files;
    std::vector<std::string> refused;
};
DicomdirFiles readDicomdir(const std::filesystem::path& dicomdir);

// Decoded stored values of every frame of one file, as Explicit VR Little Endian PixelData bytes
// (the form DCMTK's dcmconv +te writes; the shared md5 table is over these bytes).
struct StoredPixels {
    int rows = 0, columns = 0, frames = 0, samplesPerPixel = 1;
    int bitsAllocated = 0, bitsStored = 0, highBit = 0, pixelRepresentation = 0;
    std::string photometric, transferSyntax;
    std::vector<std::uint8_t> bytes;
};
// Throws hdrvr::InputError naming the file when it cannot be read or decoded, when its transfer
// syntax has no decoder (named in the message; JPEG 2000 goes through OpenJPEG), or when the pixel data is shorter than
// Rows×Columns×Frames×BitsAllocated/8 claims. maxBytes bounds the decoded size (refused above it).
StoredPixels readStoredPixels(const std::filesystem::path& file, unsigned long long maxBytes = 1ull << 32);

// The same decode without the copy: `use` sees the pixel bytes (StoredPixels::bytes left empty)
// while DCMTK still holds them. Throws as readStoredPixels does; `use` may throw too.
void visitStoredPixels(const std::filesystem::path& file, unsigned long long maxBytes,
                       const std::function<void(const StoredPixels& info, const std::uint8_t* bytes, std::size_t size)>& use);

}  // namespace hdrvr::dicom
