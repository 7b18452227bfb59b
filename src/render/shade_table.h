#pragma once
// The shading table of Phong shading limited to N JND (RenderSettings::shading, volume_renderer.h):
// m(ℓ, s) = (L(ℓ − N(1 − s)) − L_black) / (L(ℓ) − L_black), the factor by which a sample of TF level ℓ
// and Phong factor s ∈ [0, 1] scales its emission, tabulated at the integer levels 0 … ⌈ℓ_max⌉ + 1 and
// 33 Phong factors, bilinear between (the GPU path uploads `m` and interpolates it the same way).
// The same table as CpuRaycaster's (cpu/march_exact.h, shadeAt).
#include "render/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace hdrvr {

struct ShadeTable {
    int nl = 0, ns = 33;
    std::vector<float> m;  // row-major: level i, factor j at m[i·ns + j]

    void build(const RenderTables& t, double limit_jnd) {
        nl = static_cast<int>(std::ceil(t.level_max)) + 2;
        m.resize(size_t(nl) * ns);
        for (int i = 0; i < nl; ++i) {
            const double lvl = std::min(double(i), t.level_max);
            const double full = t.luminanceAtLevel(lvl) - t.black_cd_m2;
            for (int j = 0; j < ns; ++j) {
                const double s = double(j) / (ns - 1);
                const double dim = t.luminanceAtLevel(lvl - limit_jnd * (1 - s)) - t.black_cd_m2;
                m[size_t(i) * ns + j] = full > 0 ? static_cast<float>(std::clamp(dim / full, 0.0, 1.0)) : 1.0f;
            }
        }
    }
    float at(double lvl, double s) const {
        const double u = std::clamp(lvl, 0.0, double(nl - 1)), v = std::clamp(s, 0.0, 1.0) * (ns - 1);
        const int i = std::min(int(u), nl - 2), j = std::min(int(v), ns - 2);
        const double fu = u - i, fv = v - j;
        const float* r0 = &m[size_t(i) * ns];
        const float* r1 = &m[size_t(i + 1) * ns];
        const double a = r0[j] + fv * (r0[j + 1] - r0[j]);
        const double b = r1[j] + fv * (r1[j + 1] - r1[j]);
        return static_cast<float>(a + fu * (b - a));
    }
};

}  // namespace hdrvr
