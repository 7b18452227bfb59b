#include "render/analytic_scenes.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hdrvr {

namespace {

enum class Shape { Slab, Sphere, Cube };
constexpr double kRimChordVoxels = 8.0;

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Ray ∩ axis-aligned box [lo, hi] (world mm, identity axes): [t0, t1], empty when t1 <= t0.
bool boxChord(const Ray& r, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
    t0 = 0;
    t1 = std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d) {
        if (std::abs(r.dir[d]) < 1e-300) {
            if (r.origin[d] < lo[d] || r.origin[d] > hi[d]) return false;
            continue;
        }
        double a = (lo[d] - r.origin[d]) / r.dir[d], b = (hi[d] - r.origin[d]) / r.dir[d];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
    }
    return t1 > t0;
}

std::shared_ptr<Volume> cube(int n) {
    auto v = std::make_shared<Volume>();
    v->dims = {n, n, n};
    v->spacing_mm = {1, 1, 1};
    v->hu.assign(v->voxelCount(), 0.0f);
    v->description = "analytic scene";
    return v;
}

AnalyticScene distanceScene(const DisplayProfile& p, Shape shape, double opticalDepth, int n, int image) {
    AnalyticScene s;
    s.volume = cube(n);
    s.op = Operator::Dvr;
    const double c = (n - 1) * 0.5;
    const double R = 0.4 * n;            // sphere radius / slab half thickness (mm)
    // Clamp range, symmetric and attained on both sides (slab: |j − c| runs 0.5 … c).
    const double A = shape == Shape::Slab ? 0.25 * n - 0.5 : 0.3 * n;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                double d;
                if (shape == Shape::Slab) {
                    d = 0.25 * n - std::abs(j - c);  // slab across y, thickness n/2
                } else {
                    // Distance plus the trilinear bias correction: linear interpolation of r over a
                    // cell overestimates it by (h²/12)·Δr = h²/(6r) on average, so store r − 1/(6r).
                    const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
                    d = R - r + (r > 1 ? 1.0 / (6 * r) : 0.0);
                }
                s.volume->hu[s.volume->index(i, j, k)] = static_cast<float>(std::clamp(d, -A, A));
            }
    const double maxChord = shape == Shape::Slab ? 0.5 * n : 2 * R;
    s.extinction_per_mm = opticalDepth / maxChord;
    s.optical_depth = opticalDepth;
    char tauText[32];
    std::snprintf(tauText, sizeof tauText, "%g", opticalDepth);
    s.name = std::string(shape == Shape::Slab ? "slab" : "sphere") + "-tau" + tauText;
    // The level whose extinction is σ for D_ref = the largest chord: L_A·(1 − e^{−τ}) above black.
    s.bind.reference_mm = maxChord;
    s.bind.table_size = 4096;
    const double LA = p.maxLuminance().cd_m2 - p.minLuminance().cd_m2;
    const double target = p.minLuminance().cd_m2 + LA * -std::expm1(-opticalDepth);
    const double level = std::min(p.levelOf({target}), p.jndMax().value - p.jndMin().value);
    s.tf.operand = Operand::Value;
    s.tf.level.points = {{-1e-6, 0.0}, {1e-6, level}};
    s.camera.width = s.camera.height = image;
    s.camera.zoom = 1.7;  // the box fills most of the image
    return s;
}

}  // namespace

AnalyticScene slabScene(const DisplayProfile& p, double opticalDepth, int n, int image) {
    return distanceScene(p, Shape::Slab, opticalDepth, n, image);
}

AnalyticScene sphereScene(const DisplayProfile& p, double opticalDepth, int n, int image) {
    return distanceScene(p, Shape::Sphere, opticalDepth, n, image);
}

AnalyticScene constantCubeScene(const DisplayProfile& p, Operator op, double level, int n, int image) {
    if (kindOf(op) == OperatorKind::Dvr || operandOf(op) != Operand::Value)
        throw Error("constant cube scene: needs sum-value or max-value");
    AnalyticScene s;
    s.volume = cube(n);
    std::fill(s.volume->hu.begin(), s.volume->hu.end(), 100.0f);
    s.op = op;
    s.name = std::string("cube-") + (kindOf(op) == OperatorKind::Sum ? "sum" : "max");
    s.tf.operand = Operand::Value;
    s.tf.level.points = {{100.0, std::min(level, p.jndMax().value - p.jndMin().value)}};
    s.bind.reference_mm = 2.0 * n;
    s.camera.width = s.camera.height = image;
    s.camera.azimuth_deg = 30;
    s.camera.elevation_deg = 25;
    s.camera.zoom = 1.3;
    return s;
}

void computeExpected(AnalyticScene& s, const RenderTables& t) {
    const Volume& v = *s.volume;
    const CameraRig rig(s.camera, v);
    const int W = s.camera.width, H = s.camera.height;
    s.expected = Image(W, H, 1, static_cast<float>(t.black_cd_m2));
    s.mask.assign(size_t(W) * H, 0);
    const int n = v.dims[0];
    const Vec3 lo{v.origin_mm[0] - 0.5, v.origin_mm[1] - 0.5, v.origin_mm[2] - 0.5};
    const Vec3 hi{lo[0] + n, lo[1] + n, lo[2] + n};
    const double c = (n - 1) * 0.5;
    const Vec3 centre{v.origin_mm[0] + c, v.origin_mm[1] + c, v.origin_mm[2] + c};
    const bool sphere = s.name.rfind("sphere", 0) == 0, slab = s.name.rfind("slab", 0) == 0;
    const double sigma = t.kind == OperatorKind::Dvr ? t.quantity.y.back() : 0.0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const Ray r = rig.ray(x + 0.5, y + 0.5);
            double t0, t1;
            if (!boxChord(r, lo, hi, t0, t1)) continue;
            const size_t pix = size_t(y) * W + x;
            s.mask[pix] = 1;
            double L = t.black_cd_m2;
            if (t.kind == OperatorKind::Dvr) {
                double chord = 0;
                if (slab) {
                    // Slab |y − c| < n/4 (mm), the ray parallel to y: chord = thickness.
                    const double a = (centre[1] - 0.25 * n - r.origin[1]) / r.dir[1];
                    const double b = (centre[1] + 0.25 * n - r.origin[1]) / r.dir[1];
                    chord = std::max(0.0, std::min(std::max(a, b), t1) - std::max(std::min(a, b), t0));
                } else if (sphere) {
                    const Vec3 oc{centre[0] - r.origin[0], centre[1] - r.origin[1], centre[2] - r.origin[2]};
                    const double tc = dot3(oc, r.dir);
                    const double d2 = dot3(oc, oc) - tc * tc;
                    const double R = 0.4 * n;
                    chord = d2 < R * R ? 2 * std::sqrt(R * R - d2) : 0.0;
                    // Near the silhouette the voxelised surface (trilinear interpolation of the
                    // distance field, off by ~h²/8R) and not the integration sets the error; pixels
                    // whose chord is shorter than kRimChordVoxels voxels are not compared.
                    if (chord > 0 && chord < kRimChordVoxels) s.mask[pix] = 0;
                }
                L = t.black_cd_m2 + t.above_black_cd_m2 * -std::expm1(-sigma * chord);
            } else if (t.kind == OperatorKind::Sum) {
                L = std::min(t.peak_cd_m2, t.black_cd_m2 + t.quantity.y.front() * (t1 - t0) / t.reference_mm);
            } else {
                L = t.luminanceAtLevel(t.level_tf(100.0));
            }
            s.expected.data[pix] = static_cast<float>(L);
        }
}

}  // namespace hdrvr
