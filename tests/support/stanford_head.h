#pragma once
// The Stanford CT head (shared data) for the CPU renderer's tests, read once per test binary, and the
// DVR TF bench render uses on it (air and soft tissue transparent, bone bright; raw levels).
#include "render/io/raw_volume.h"
#include "render/transfer_function.h"

#include <filesystem>
#include <memory>

namespace hdrvr::test {

inline const std::filesystem::path kStanfordHead = std::filesystem::path(HDRVR_SHARED_DATA) / "vol_stanford_cthead";

inline std::shared_ptr<Volume> stanfordHead() {
    static std::shared_ptr<Volume> v = std::make_shared<Volume>(readStanfordCtHead(kStanfordHead));
    return v;
}

inline TransferFunction boneTf(double steps) {
    TransferFunction tf;
    tf.level.points = {{900, 0}, {1000, 0.15 * steps}, {1150, 0.2 * steps}, {1300, 0.2 * steps}, {1600, 0.95 * steps}};
    return tf;
}

}  // namespace hdrvr::test
