#pragma once
// Sampling for the CPU ray caster's marches: clamped trilinear interpolation of a field at double
// positions (Grid) and at 32.32 fixed-point positions a march steps by integer additions
// (FixedSampler), and the inlined floor/ceil the per-cell bookkeeping uses. Header-only: every
// march inlines them (they are the innermost work of a render).
#include "render/camera.h"
#include "render/derived_fields.h"
#include "render/transfer_function.h"  // HDRVR_HOT_INLINE
#include "core/volume.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace hdrvr::cpu {

// The trilinear interpolation of the cell whose lower corner is p (offsets ox, oy, oz to the upper
// corners), at fractions fx, fy, fz.
HDRVR_HOT_INLINE float trilinear(const float* p, size_t ox, size_t oy, size_t oz, float fx, float fy, float fz) {
    const float c00 = p[0] + fx * (p[ox] - p[0]);
    const float c10 = p[oy] + fx * (p[oy + ox] - p[oy]);
    const float c01 = p[oz] + fx * (p[oz + ox] - p[oz]);
    const float c11 = p[oz + oy] + fx * (p[oz + oy + ox] - p[oz + oy]);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
}

struct Grid {
    const float* d = nullptr;
    double xmax = 0, ymax = 0, zmax = 0;  // n − 1 per axis
    int imax = 0, jmax = 0, kmax = 0;     // the last valid lower corner: max(0, n − 2)
    size_t sy = 1, sz = 1;
    size_t ox = 0, oy = 0, oz = 0;        // offsets to the upper corner (0 along an axis of one voxel)

    Grid(const Field& f, const Volume& v)
        : d(f.data.data()), xmax(v.dims[0] - 1), ymax(v.dims[1] - 1), zmax(v.dims[2] - 1),
          imax(std::max(0, v.dims[0] - 2)), jmax(std::max(0, v.dims[1] - 2)), kmax(std::max(0, v.dims[2] - 2)),
          sy(size_t(v.dims[0])), sz(size_t(v.dims[0]) * v.dims[1]), ox(v.dims[0] > 1 ? 1 : 0),
          oy(v.dims[1] > 1 ? sy : 0), oz(v.dims[2] > 1 ? sz : 0) {}

    // Trilinear, clamped to the voxel centres (clamp-to-edge beyond them). The lower corner is kept at
    // most n − 2, so the upper one always exists; at x = n − 1 the fraction is then 1 (the same value).
    HDRVR_HOT_INLINE float sample(double x, double y, double z) const {
        x = std::clamp(x, 0.0, xmax);
        y = std::clamp(y, 0.0, ymax);
        z = std::clamp(z, 0.0, zmax);
        const int i0 = std::min(int(x), imax), j0 = std::min(int(y), jmax), k0 = std::min(int(z), kmax);
        const float fx = float(x - i0), fy = float(y - j0), fz = float(z - k0);
        return trilinear(d + (size_t(k0) * sz + size_t(j0) * sy + size_t(i0)), ox, oy, oz, fx, fy, fz);
    }
};

// Trilinear samples at positions in 32.32 fixed point (a march steps them by integer additions; floor
// and fraction are a shift and a subtraction). at() needs positions in [0, n − 1) on every axis;
// clamped() takes any, clamped to [0, n − 1] (clamp to edge, as Grid::sample: the lower corner stays
// ≤ n − 2, where the fraction may then reach 1). Positions differ from the double ones by < 2⁻³² voxel.
struct FixedSampler {
    const float* d;
    size_t sy, sz, ox, oy, oz;
    std::int64_t iMax, jMax, kMax, xTop, yTop, zTop;
    explicit FixedSampler(const Grid& g)
        : d(g.d), sy(g.sy), sz(g.sz), ox(g.ox), oy(g.oy), oz(g.oz), iMax(g.imax), jMax(g.jmax), kMax(g.kmax),
          xTop(std::int64_t(g.xmax) << 32), yTop(std::int64_t(g.ymax) << 32), zTop(std::int64_t(g.zmax) << 32) {}
    HDRVR_HOT_INLINE float at(std::int64_t X, std::int64_t Y, std::int64_t Z) const {
        const std::int64_t i0 = std::min(X >> 32, iMax), j0 = std::min(Y >> 32, jMax), k0 = std::min(Z >> 32, kMax);
        constexpr float kInv = 1.0f / 4294967296.0f;
        const float fx = float(X - (i0 << 32)) * kInv, fy = float(Y - (j0 << 32)) * kInv, fz = float(Z - (k0 << 32)) * kInv;
        return trilinear(d + (size_t(k0) * sz + size_t(j0) * sy + size_t(i0)), ox, oy, oz, fx, fy, fz);
    }
    HDRVR_HOT_INLINE float clamped(std::int64_t X, std::int64_t Y, std::int64_t Z) const {
        return at(std::clamp(X, std::int64_t(0), xTop), std::clamp(Y, std::int64_t(0), yTop), std::clamp(Z, std::int64_t(0), zTop));
    }
};

// floor/ceil for |x| < 2⁶², inlined: without SSE4.1 (the Debian amd64 baseline) std::floor is a libm
// call, which the per-cell and per-ray bookkeeping paid for measurably.
inline double floorFast(double x) {
    const double f = double(static_cast<std::int64_t>(x));
    return f > x ? f - 1 : f;
}
inline double ceilFast(double x) {
    const double f = double(static_cast<std::int64_t>(x));
    return f < x ? f + 1 : f;
}

// 32.32 fixed point (positions in voxels; |v| < 2³¹).
inline std::int64_t toFixed(double v) { return static_cast<std::int64_t>(v * 4294967296.0); }

inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace hdrvr::cpu
