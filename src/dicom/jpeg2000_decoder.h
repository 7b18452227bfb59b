#pragma once
// JPEG 2000 (transfer syntaxes 1.2.840.10008.1.2.4.90/.91) through OpenJPEG, which DCMTK's free
// codecs lack. One frame's codestream (J2K, or a JP2 file) → stored values.
#include <cstddef>
#include <cstdint>
#include <string>

namespace hdrvr::dicom {

// Decodes `size` bytes into rows×columns samples of bitsAllocated bits, little-endian, at `out`.
// Returns "" on success, else why not (size mismatch, more than one component, decoder error).
std::string decodeJpeg2000Frame(const std::uint8_t* data, std::size_t size, int rows, int columns, int bitsAllocated,
                                std::uint8_t* out);

}  // namespace hdrvr::dicom
