#pragma once
// Shared helpers for the render tests: built-in display profiles and small synthetic volumes.
#include "core/error.h"
#include "hdr/io/profile_json.h"
#include "core/volume.h"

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

}  // namespace hdrvr::test
