#include "render/volume_renderer.h"

#include "core/error.h"
#include "core/format_number.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hdrvr {

void checkRenderSettings(const RenderSettings& s) {
    if (!(s.step_voxels >= kMinStepVoxels) || !std::isfinite(s.step_voxels) || s.step_voxels > 64)
        throw InputError("render: step " + formatNumber(s.step_voxels) + " voxels; expected " + formatNumber(kMinStepVoxels) +
                         " … 64 voxels");
    if (!(s.early_termination >= 0 && s.early_termination < 1))
        throw InputError("render: early termination " + std::to_string(s.early_termination) +
                         "; expected a transmittance in [0, 1)");
    if (s.shading.enabled && !(s.shading.limit_jnd >= 0 && std::isfinite(s.shading.limit_jnd)))
        throw InputError("render: shading limit " + std::to_string(s.shading.limit_jnd) + " JND; expected >= 0 JND");
}

void checkRenderSettings(const RenderSettings& s, const Camera& camera, const Volume& volume) {
    checkRenderSettings(s);
    double diagonalVoxels = 0;
    for (int a = 0; a < 3; ++a) diagonalVoxels += double(volume.dims[a]) * volume.dims[a];
    const double samples = double(std::max(camera.width, 0)) * std::max(camera.height, 0) * std::sqrt(diagonalVoxels) / s.step_voxels;
    if (samples > kMaxRenderSamples)
        throw InputError("render: about " + formatNumber(samples) + " samples (" + std::to_string(camera.width) + "x" +
                         std::to_string(camera.height) + " pixels, step " + formatNumber(s.step_voxels) + " voxels through " +
                         std::to_string(volume.dims[0]) + "x" + std::to_string(volume.dims[1]) + "x" +
                         std::to_string(volume.dims[2]) + " voxels); at most " + formatNumber(kMaxRenderSamples) +
                         ": a larger step or a smaller image");
}

}  // namespace hdrvr
