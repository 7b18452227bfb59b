#include "render/volume_renderer.h"

#include "core/error.h"
#include "core/format_number.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hdrvr {

RenderSettings fullQualitySettings(OperatorKind kind) {
    RenderSettings s;
    s.step_voxels = 0.5;
    s.cubic_cells = true;
    if (kind == OperatorKind::Max) s.cubic_max_step_voxels = 1.0 / 8;
    return s;
}

void checkRenderSettings(const RenderSettings& s) {
    if (!(s.step_voxels >= kMinStepVoxels) || !std::isfinite(s.step_voxels) || s.step_voxels > 64)
        throw InputError("render: step " + formatNumber(s.step_voxels) + " voxels; expected " + formatNumber(kMinStepVoxels) +
                         " … 64 voxels");
    if (!(s.early_termination >= 0 && s.early_termination < 1))
        throw InputError("render: early termination " + std::to_string(s.early_termination) +
                         "; expected a transmittance in [0, 1)");
    if (s.shading.enabled && !(s.shading.limit_jnd >= 0 && std::isfinite(s.shading.limit_jnd)))
        throw InputError("render: shading limit " + std::to_string(s.shading.limit_jnd) + " JND; expected >= 0 JND");
    if (!(s.cubic_max_step_voxels == 0 || (s.cubic_max_step_voxels >= kMinStepVoxels && s.cubic_max_step_voxels <= 64)))
        throw InputError("render: cubic max step " + formatNumber(s.cubic_max_step_voxels) + " voxels; expected 0 (the exact maximum) or " +
                         formatNumber(kMinStepVoxels) + " … 64 voxels");
    checkCuts(s.cuts);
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

// The result helpers every renderer shares (volume_renderer.h).
void sumToLuminance(const std::vector<double>& sumAcc, const RenderTables& t, RenderResult& out) {
    double scale = 1.0 / t.reference_mm;
    if (t.sum_normalization == SumNormalization::ImageMax) {
        const double top = *std::max_element(t.level.y.begin(), t.level.y.end());
        const double mx = sumAcc.empty() ? 0.0 : *std::max_element(sumAcc.begin(), sumAcc.end());
        scale = mx > 0 ? (t.luminanceAtLevel(top) - t.black_cd_m2) / mx : 0.0;
    }
    for (size_t i = 0; i < sumAcc.size(); ++i) {
        double L = t.black_cd_m2 + sumAcc[i] * scale;
        if (L > t.peak_cd_m2) {
            L = t.peak_cd_m2;
            ++out.clipped_pixels;
        }
        out.luminance.data[i] = static_cast<float>(L);
    }
}

RenderResult blankResult(int W, int H, const RenderTables& t, double step_mm) {
    RenderResult out;
    out.step_mm = step_mm;
    out.luminance = Image(W, H, 1, static_cast<float>(t.black_cd_m2));
    if (t.chroma) {
        out.a_star = Image(W, H, 1, 0.0f);
        out.b_star = Image(W, H, 1, 0.0f);
    }
    if (t.kind == OperatorKind::Max) {
        out.projected = Image(W, H, 1, 0.0f);
        out.hit.assign(size_t(W) * H, 0);
    }
    return out;
}

Image applyMaxTf(const RenderResult& r, const RenderTables& t) {
    Image out(r.projected.width, r.projected.height, 1, static_cast<float>(t.black_cd_m2));
    for (size_t i = 0; i < out.data.size(); ++i)
        if (i < r.hit.size() && r.hit[i])
            out.data[i] = static_cast<float>(t.luminanceAtLevel(t.level_tf(r.projected.data[i])));
    return out;
}

}  // namespace hdrvr
