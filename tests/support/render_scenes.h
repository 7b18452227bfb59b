#pragma once
// Shared helpers for the render tests: built-in display profiles and small synthetic volumes.
#include "core/error.h"
#include "hdr/io/profile_json.h"
#include "core/volume.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace hdrvr::test {

inline DisplayProfile profile(const std::string& name = "hdr-projector-2700") {
    return ProfileLibrary({std::filesystem::path(HDRVR_SOURCE_RESOURCES) / "displays"}).load(name);
}

inline std::shared_ptr<Volume> constantVolume(int nx, int ny, int nz, float value,
                                              std::array<double, 3> spacing = {1, 1, 1}) {
    auto v = std::make_shared<Volume>();
    v->dims = {nx, ny, nz};
    v->spacing_mm = spacing;
    v->hu.assign(v->voxelCount(), value);
    return v;
}

// A noise volume whose size is no multiple of the macro cells, anisotropic: a sphere of bright noise
// (1000 … 2024) in faint noise (0 … 25.6), with bright voxels (2000) scattered on three faces.
inline std::shared_ptr<Volume> noiseVolume() {
    auto v = std::make_shared<Volume>();
    v->dims = {37, 29, 23};
    v->spacing_mm = {0.7, 1.0, 2.5};
    v->hu.resize(v->voxelCount());
    std::uint32_t r = 12345;
    for (int k = 0; k < v->dims[2]; ++k)
        for (int j = 0; j < v->dims[1]; ++j)
            for (int i = 0; i < v->dims[0]; ++i) {
                r = r * 1664525u + 1013904223u;
                const float noise = float(r >> 22) * 0.25f;  // 0 … 256 in steps of 1/4
                const double dx = i - 20.0, dy = j - 12.0, dz = (k - 9.0) * 2.5 / 0.7;
                float x = std::sqrt(dx * dx + dy * dy + dz * dz) < 9 ? 1000 + 4 * noise : 0.1f * noise;
                if ((i == 0 || j == v->dims[1] - 1 || k == 0) && (i + j + k) % 7 == 0) x = 2000;
                v->hu[v->index(i, j, k)] = x;
            }
    return v;
}

}  // namespace hdrvr::test
