#pragma once
// A CT volume as the importer hands it out and the renderers read it: HU on a regular grid with its
// geometry in millimetres, in DICOM patient coordinates (LPS). Standard library only; both
// src/dicom (which fills it) and src/render (which reads it) use it.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr {

// The largest voxel magnitude the renderers take: value × gradient magnitude (the product operand)
// of two such values stays far inside float's range (3.4e38), so no finite input gives a non-finite
// pixel. CT values are within a few 10⁴ HU; raw 32-bit data within 4.3e9.
constexpr double kMaxVolumeValue = 1e12;

struct Volume {
    std::array<int, 3> dims{0, 0, 0};              // columns (i), rows (j), slices (k); i fastest
    std::array<double, 3> spacing_mm{1, 1, 1};     // along i, j, k
    std::array<double, 3> origin_mm{0, 0, 0};      // LPS centre of voxel (0, 0, 0)
    // Direction cosines in LPS: axis[0] = row direction (i), axis[1] = column direction (j),
    // axis[2] = stacking direction (k). Orthonormal after the importer's tilt correction.
    std::array<std::array<double, 3>, 3> axis{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    std::vector<float> hu;                         // dims[0]·dims[1]·dims[2] values, HU (or raw units)
    // Voxels equal to this value are padding (outside the scanned field): renderers treat them as
    // empty and histograms leave them out.
    std::optional<float> padding;
    std::string modality;     // "CT", …; empty for raw volumes
    // True only where the values are Hounsfield units: the DICOM importer sets it for CT, whose modality
    // LUT (RescaleSlope/Intercept) gives HU (PS3.3 C.8.2.1.1.1). Raw, Stanford and other data keep
    // their stored units and must not be labelled HU.
    bool values_hu = false;
    std::string description;  // series description; never patient identity

    size_t voxelCount() const { return static_cast<size_t>(dims[0]) * dims[1] * dims[2]; }
    size_t index(int i, int j, int k) const {
        return (static_cast<size_t>(k) * dims[1] + j) * dims[0] + i;
    }
    float at(int i, int j, int k) const { return hu[index(i, j, k)]; }
    bool isPadding(float v) const { return padding && v == *padding; }
};

}  // namespace hdrvr
