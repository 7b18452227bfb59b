#pragma once
// Raw classic volumes (no header): the Stanford CT head (113 slices of 256×256 16-bit big-endian),
// the tooth and engine (uint8, the engine gzip-compressed). Part of hdrvr_render_io (zlib).
#include "core/progress.h"
#include "core/volume.h"

#include <array>
#include <filesystem>
#include <string>

namespace hdrvr {

enum class RawSampleType { U8, U16LE, U16BE, I16LE, I16BE, F32LE };

struct RawVolumeSpec {
    std::filesystem::path file;
    std::array<int, 3> dims{0, 0, 0};
    RawSampleType type = RawSampleType::U8;
    std::array<double, 3> spacing_mm{1, 1, 1};
};

// "FILE:WxHxD:TYPE[:SXxSYxSZ]", TYPE one of uint8, uint16le, uint16be, int16le, int16be, float32le;
// spacing in mm. Throws InputError naming the part that is wrong.
RawVolumeSpec parseRawVolumeSpec(const std::string& text);
// Reads a raw file (gzip when it ends in .gz). Throws InputError when the file is missing, too short or
// too long for the dims and type.
Volume readRawVolume(const RawVolumeSpec& spec);

// The Stanford CT head folder: files CThead.1 … CThead.N (N ≥ 1), each 256×256 uint16 big-endian,
// voxel aspect 1:1:2 (read as 1 × 1 × 2 mm). Slice 1 is the top of the head, so the stacking axis is
// inferior (axis[2] = −z in LPS) and a frontal view shows the face upright. Reports ("read", slices)
// through `progress`; a cancel there throws hdrvr::Cancelled.
bool isStanfordCtHeadFolder(const std::filesystem::path& folder);
Volume readStanfordCtHead(const std::filesystem::path& folder, const ProgressCallback& progress = {});

}  // namespace hdrvr
