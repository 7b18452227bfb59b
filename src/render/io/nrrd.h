#pragma once
// NRRD (teem's "nearly raw raster data", http://teem.sourceforge.net/nrrd/format.html) for Volume:
// the geometry travels as `space: left-posterior-superior`, `space directions` (axis × spacing, mm)
// and `space origin` (mm), so any NRRD viewer (3D Slicer, ITK-SNAP) can check it. Standard library only.
#include "core/progress.h"
#include "core/volume.h"

#include <filesystem>

namespace hdrvr {

// Writes float32 little-endian raw data with an attached header, as one AtomicFile (hdr/output_set.h):
// the file appears complete or not at all, and a link at `path` is replaced, never written through.
// Reports "write" progress in bytes; a cancel through it throws hdrvr::Cancelled and leaves nothing.
// Throws hdrvr::OutputError naming the file and the system's reason when it cannot be written, and
// hdrvr::InputError when the volume's dims and voxel count disagree.
void writeNrrd(const std::filesystem::path& path, const Volume& volume, const ProgressCallback& progress = {});

// Reads a 3-D scalar NRRD with raw encoding (attached, or detached: one `data file`, a
// "name.%d first last step" pattern, or LIST),
// type int8/uint8/int16/uint16/int32/uint32/float/double, either endianness; values are converted to
// float. Without `space directions` the axes are the identity and `spacings` (default 1 mm) is used.
// Throws hdrvr::InputError naming the file and the field that is missing or unsupported.
Volume readNrrd(const std::filesystem::path& path);

}  // namespace hdrvr
