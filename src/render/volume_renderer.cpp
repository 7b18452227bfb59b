#include "render/volume_renderer.h"

#include "hdr/error.h"

#include <cmath>
#include <string>

namespace hdrvr {

void checkRenderSettings(const RenderSettings& s) {
    if (!(s.step_voxels > 0) || !std::isfinite(s.step_voxels) || s.step_voxels > 64)
        throw InputError("render: step " + std::to_string(s.step_voxels) + " voxels; expected (0, 64] voxels");
    if (!(s.early_termination >= 0 && s.early_termination < 1))
        throw InputError("render: early termination " + std::to_string(s.early_termination) +
                         "; expected a transmittance in [0, 1)");
    if (s.shading.enabled && !(s.shading.limit_jnd >= 0 && std::isfinite(s.shading.limit_jnd)))
        throw InputError("render: shading limit " + std::to_string(s.shading.limit_jnd) + " JND; expected >= 0 JND");
}

}  // namespace hdrvr
