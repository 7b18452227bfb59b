#include "render/cpu_raycaster.h"

#include "hdr/error.h"
#include "hdr/gsdf.h"
#include "hdr/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

namespace hdrvr {

namespace {

struct Grid {
    const float* d = nullptr;
    int nx = 1, ny = 1, nz = 1;
    size_t sy = 1, sz = 1;

    Grid(const Field& f, const Volume& v)
        : d(f.data.data()), nx(v.dims[0]), ny(v.dims[1]), nz(v.dims[2]), sy(size_t(v.dims[0])),
          sz(size_t(v.dims[0]) * v.dims[1]) {}

    // Trilinear, clamped to the voxel centres (clamp-to-edge beyond them).
    float sample(double x, double y, double z) const {
        x = std::clamp(x, 0.0, double(nx - 1));
        y = std::clamp(y, 0.0, double(ny - 1));
        z = std::clamp(z, 0.0, double(nz - 1));
        const int i0 = int(x), j0 = int(y), k0 = int(z);
        const int i1 = std::min(i0 + 1, nx - 1), j1 = std::min(j0 + 1, ny - 1), k1 = std::min(k0 + 1, nz - 1);
        const float fx = float(x - i0), fy = float(y - j0), fz = float(z - k0);
        const size_t a = size_t(k0) * sz, b = size_t(k1) * sz, c = size_t(j0) * sy, e = size_t(j1) * sy;
        const float c00 = d[a + c + i0] + fx * (d[a + c + i1] - d[a + c + i0]);
        const float c10 = d[a + e + i0] + fx * (d[a + e + i1] - d[a + e + i0]);
        const float c01 = d[b + c + i0] + fx * (d[b + c + i1] - d[b + c + i0]);
        const float c11 = d[b + e + i0] + fx * (d[b + e + i1] - d[b + e + i0]);
        const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
        return c0 + fz * (c1 - c0);
    }
};

// Shading modulation m(ℓ, s) = (L(ℓ − N(1 − s)) − L_black) / (L(ℓ) − L_black), bilinear in (ℓ, s).
struct ShadeTable {
    int nl = 0, ns = 33;
    std::vector<float> m;
    void build(const RenderTables& t, double limit) {
        nl = static_cast<int>(std::ceil(t.level_max)) + 2;
        m.resize(size_t(nl) * ns);
        for (int i = 0; i < nl; ++i) {
            const double lvl = std::min(double(i), t.level_max);
            const double full = t.luminanceAtLevel(lvl) - t.black_cd_m2;
            for (int j = 0; j < ns; ++j) {
                const double s = double(j) / (ns - 1);
                const double dim = t.luminanceAtLevel(lvl - limit * (1 - s)) - t.black_cd_m2;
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

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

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

Image applyMaxTf(const RenderResult& r, const RenderTables& t) {
    Image out(r.projected.width, r.projected.height, 1, static_cast<float>(t.black_cd_m2));
    for (size_t i = 0; i < out.data.size(); ++i)
        if (i < r.hit.size() && r.hit[i])
            out.data[i] = static_cast<float>(t.luminanceAtLevel(t.level_tf(r.projected.data[i])));
    return out;
}

RenderResult CpuRaycaster::render(const DerivedFields& fields, const RenderTables& t, const Camera& camera,
                                  const RenderSettings& s) {
    if (!(s.step_voxels > 0) || !std::isfinite(s.step_voxels) || s.step_voxels > 64)
        throw InputError("render: step " + std::to_string(s.step_voxels) + " voxels; expected (0, 64] voxels");
    if (!(s.early_termination >= 0 && s.early_termination < 1))
        throw InputError("render: early termination " + std::to_string(s.early_termination) +
                         "; expected a transmittance in [0, 1)");
    if (s.shading.enabled && !(s.shading.limit_jnd >= 0 && std::isfinite(s.shading.limit_jnd)))
        throw InputError("render: shading limit " + std::to_string(s.shading.limit_jnd) + " JND; expected >= 0 JND");
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpuStart = std::clock();
    const Volume& vol = fields.volume();
    const CameraRig rig(camera, vol);

    const bool isDvr = t.kind == OperatorKind::Dvr, isSum = t.kind == OperatorKind::Sum, isMax = t.kind == OperatorKind::Max;
    const bool shading = s.shading.enabled && !isMax;
    const bool context = t.context && !isMax;
    const bool preint = s.preintegrate && !isMax && !context;
    const bool chroma = t.chroma;
    const bool split = s.split_at_cells;

    const Grid g(fields.field(t.operand), vol);
    const Grid* gv = nullptr;  // value field (shading normals)
    const Grid* gg = nullptr;  // gradient field (context)
    std::optional<Grid> valueGrid, gradGrid;
    if (shading) gv = &valueGrid.emplace(fields.field(Operand::Value), vol);
    if (context) gg = &gradGrid.emplace(fields.field(Operand::Gradient), vol);
    ShadeTable shade;
    if (shading) shade.build(t, s.shading.limit_jnd);

    double minSpacing = std::min({vol.spacing_mm[0], vol.spacing_mm[1], vol.spacing_mm[2]});
    const double h = s.step_voxels * minSpacing;

    // Macro cells: per cell "nothing to integrate" (DVR/sum) or the cell max (max).
    const bool skipping = s.empty_space_skipping;
    const MacroCells* mc = skipping ? &fields.macroCells(t.operand) : nullptr;
    const MacroCells* mcg = skipping && context ? &fields.macroCells(Operand::Gradient) : nullptr;
    std::vector<std::uint8_t> emptyCell;
    if (mc && !isMax) {
        emptyCell.resize(mc->min.size());
        for (size_t c = 0; c < emptyCell.size(); ++c) {
            bool empty = !t.anyNonzero(mc->min[c], mc->max[c]);
            if (empty && context) empty = !t.contextAnyNonzero(mcg->min[c], mcg->max[c]);
            emptyCell[c] = empty;
        }
    }

    RenderResult out;
    out.step_mm = h;
    const int W = camera.width, H = camera.height;
    out.luminance = Image(W, H, 1, static_cast<float>(t.black_cd_m2));
    if (chroma) {
        out.a_star = Image(W, H, 1, 0.0f);
        out.b_star = Image(W, H, 1, 0.0f);
    }
    if (isMax) {
        out.projected = Image(W, H, 1, 0.0f);
        out.hit.assign(size_t(W) * H, 0);
    }
    std::vector<double> sumAcc(isSum ? size_t(W) * H : 0, 0.0);

    // World → voxel coordinates: p_vox[d] = dot(p − origin, axis_d) / spacing_d.
    Vec3 inv;
    for (int d = 0; d < 3; ++d) inv[d] = 1.0 / vol.spacing_mm[d];
    const double LA = t.above_black_cd_m2;
    const double eps = s.early_termination;
    const Shading sh = s.shading;

    std::atomic<int> nextRow{0}, rowsDone{0};
    std::atomic<bool> cancelled{false};
    std::atomic<std::uint64_t> samplesTotal{0}, skippedTotal{0};
    std::mutex progressMutex;
    const unsigned workers = workerCount();

    parallelFor(0, workers, [&](std::ptrdiff_t w0, std::ptrdiff_t w1) {
        for (std::ptrdiff_t w = w0; w < w1; ++w) {
            std::uint64_t samples = 0, skipped = 0;
            for (int y = nextRow++; y < H && !cancelled; y = nextRow++) {
                for (int x = 0; x < W; ++x) {
                    const Ray ray = rig.ray(x + 0.5, y + 0.5);
                    Vec3 o, dv;
                    const Vec3 rel{ray.origin[0] - vol.origin_mm[0], ray.origin[1] - vol.origin_mm[1],
                                   ray.origin[2] - vol.origin_mm[2]};
                    for (int d = 0; d < 3; ++d) {
                        o[d] = dot(rel, vol.axis[d]) * inv[d];
                        dv[d] = dot(ray.dir, vol.axis[d]) * inv[d];
                    }
                    // Slab intersection with the voxel box [−0.5, n − 0.5].
                    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
                    bool miss = false;
                    for (int d = 0; d < 3 && !miss; ++d) {
                        const double lo = -0.5, hi = vol.dims[d] - 0.5;
                        if (std::abs(dv[d]) < 1e-300) {
                            if (o[d] < lo || o[d] > hi) miss = true;
                            continue;
                        }
                        double ta = (lo - o[d]) / dv[d], tb = (hi - o[d]) / dv[d];
                        if (ta > tb) std::swap(ta, tb);
                        t0 = std::max(t0, ta);
                        t1 = std::min(t1, tb);
                    }
                    if (miss || !(t1 > t0)) continue;
                    auto pos = [&](double tt, Vec3& p) {
                        for (int d = 0; d < 3; ++d) p[d] = o[d] + tt * dv[d];
                    };
                    auto cellOf = [&](const Vec3& p) {
                        int c[3];
                        for (int d = 0; d < 3; ++d)
                            c[d] = std::clamp(static_cast<int>(std::floor((p[d] + 0.5) / mc->block)), 0, mc->cells[d] - 1);
                        return std::array<int, 3>{c[0], c[1], c[2]};
                    };
                    auto cellExit = [&](const Vec3& p, const std::array<int, 3>& c, double tt) {
                        double te = std::numeric_limits<double>::infinity();
                        for (int d = 0; d < 3; ++d) {
                            if (std::abs(dv[d]) < 1e-300) continue;
                            const double plane = dv[d] > 0 ? (c[d] + 1) * mc->block - 0.5 : c[d] * mc->block - 0.5;
                            te = std::min(te, tt + (plane - p[d]) / dv[d]);
                        }
                        return te;
                    };
                    auto shadeAt = [&](const Vec3& p, double lvl) -> double {
                        if (!shading) return 1.0;
                        Vec3 n{0, 0, 0};
                        for (int d = 0; d < 3; ++d) {
                            Vec3 a = p, b = p;
                            a[d] -= 1;
                            b[d] += 1;
                            const double gd = (double(gv->sample(b[0], b[1], b[2])) - gv->sample(a[0], a[1], a[2])) *
                                              0.5 * inv[d];
                            for (int e = 0; e < 3; ++e) n[e] += gd * vol.axis[d][e];
                        }
                        const double len = std::sqrt(dot(n, n));
                        if (!(len > 0)) return 1.0;
                        const double nl = std::abs(dot(n, ray.dir)) / len;
                        const double f = std::min(1.0, sh.ambient + sh.diffuse * nl + sh.specular * std::pow(nl, sh.shininess));
                        return shade.at(lvl, f);
                    };

                    const double len = t1 - t0;
                    const std::int64_t nSeg = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(len / h - 1e-9)));
                    double T = 1, I = 0, wsum = 0, wa = 0, wb = 0, acc = 0;
                    float maxX = -std::numeric_limits<float>::infinity();
                    bool hit = false, haveFront = false;
                    float xf = 0;
                    Vec3 p;
                    // Trilinear interpolation is only C0 across the planes through voxel centres
                    // (integer coordinates): with split_at_cells every step is cut there, so each piece
                    // lies in one cell, where the field along the ray is a smooth cubic.
                    double tNext[3], tStep[3];
                    auto syncPlanes = [&](double tt) {
                        for (int d = 0; d < 3; ++d) {
                            if (!split || std::abs(dv[d]) < 1e-12 || vol.dims[d] == 1) {
                                tNext[d] = tStep[d] = std::numeric_limits<double>::infinity();
                                continue;
                            }
                            const double pd = o[d] + tt * dv[d];
                            const double next = dv[d] > 0 ? std::floor(pd) + 1 : std::ceil(pd) - 1;
                            tNext[d] = tt + (next - pd) / dv[d];
                            tStep[d] = 1.0 / std::abs(dv[d]);
                        }
                    };
                    syncPlanes(t0);
                    // One piece [a, b]: returns true when the ray terminates early.
                    auto piece = [&](double a, double b, bool planeAtB) -> bool {
                        const double ds = b - a;
                        ++samples;
                        pos(0.5 * (a + b), p);
                        const bool pad = fields.hasPadding() && fields.isPaddingAt(p[0], p[1], p[2]);
                        if (isMax) {
                            if (!pad) {
                                float xv = g.sample(p[0], p[1], p[2]);
                                if (planeAtB) {  // the kink itself: where a maximum between cells sits
                                    Vec3 pb;
                                    pos(b, pb);
                                    xv = std::max(xv, g.sample(pb[0], pb[1], pb[2]));
                                    ++samples;
                                }
                                if (!hit || xv > maxX) maxX = xv;
                                hit = true;
                            }
                            return false;
                        }
                        double q = 0, qa = 0, qb = 0, xmid = 0;
                        if (preint) {
                            if (!haveFront) {
                                Vec3 pa;
                                pos(a, pa);
                                xf = g.sample(pa[0], pa[1], pa[2]);
                            }
                            Vec3 pb;
                            pos(b, pb);
                            const float xb = g.sample(pb[0], pb[1], pb[2]);
                            if (!pad) {
                                q = t.quantity_integral.mean(xf, xb);
                                if (chroma && q > 0) {
                                    qa = t.qa_integral.mean(xf, xb) / q;
                                    qb = t.qb_integral.mean(xf, xb) / q;
                                }
                                xmid = 0.5 * (double(xf) + xb);
                            }
                            xf = xb;
                            haveFront = true;
                        } else if (!pad) {
                            xmid = g.sample(p[0], p[1], p[2]);
                            q = t.quantity.at(xmid);
                            if (context && !(q > 0)) q = t.context_quantity.at(gg->sample(p[0], p[1], p[2]));
                            if (chroma) {
                                qa = t.a_star.at(xmid);
                                qb = t.b_star.at(xmid);
                            }
                        }
                        if (!(q > 0)) return false;
                        const double m = shading ? shadeAt(p, t.level.at(xmid)) : 1.0;
                        const double alpha = isDvr ? -std::expm1(-q * ds) : 0.0;  // exact for any Δs
                        const double wgt = isDvr ? T * alpha * m : q * ds * m;
                        if (isDvr) {
                            I += wgt;
                            T *= 1.0 - alpha;
                        } else {
                            acc += wgt;
                        }
                        if (chroma) {
                            wsum += wgt;
                            wa += wgt * qa;
                            wb += wgt * qb;
                        }
                        return isDvr && T < eps;
                    };
                    bool done = false;
                    double tCheck = -std::numeric_limits<double>::infinity();
                    for (std::int64_t k = 0; k < nSeg && !done;) {
                        const double ta = t0 + double(k) * h;
                        const double tb = std::min(t0 + double(k + 1) * h, t1);
                        if (mc && ta >= tCheck) {
                            // Checked once per macro cell: on entering it (tCheck = where the ray
                            // leaves the last non-empty cell).
                            pos(ta, p);
                            const auto c = cellOf(p);
                            const size_t ci = mc->index(c[0], c[1], c[2]);
                            const bool empty = isMax ? (hit && mc->max[ci] <= maxX) : emptyCell[ci] != 0;
                            const double tExitCell = cellExit(p, c, ta);
                            if (!empty) tCheck = tExitCell;
                            if (empty) {
                                const auto kNew = static_cast<std::int64_t>(std::floor((tExitCell - t0) / h));
                                if (kNew > k) {
                                    skipped += std::uint64_t(std::min(kNew, nSeg) - k);
                                    k = kNew;
                                    haveFront = false;
                                    if (split) syncPlanes(t0 + double(k) * h);
                                    continue;
                                }
                            }
                        }
                        double a = ta;
                        for (;;) {
                            int axis = 0;
                            if (tNext[1] < tNext[axis]) axis = 1;
                            if (tNext[2] < tNext[axis]) axis = 2;
                            if (split && tNext[axis] < tb - 1e-9 * h) {
                                const double b = std::max(a, tNext[axis]);
                                tNext[axis] += tStep[axis];
                                if (b - a > 1e-9 * h && piece(a, b, true)) {
                                    done = true;
                                    break;
                                }
                                a = b;
                                continue;
                            }
                            if (piece(a, tb, false)) done = true;
                            break;
                        }
                        ++k;
                    }
                    const size_t pix = size_t(y) * W + x;
                    if (isDvr) {
                        out.luminance.data[pix] = static_cast<float>(t.black_cd_m2 + LA * I);
                    } else if (isSum) {
                        sumAcc[pix] = acc;
                    } else {
                        out.hit[pix] = hit;
                        out.projected.data[pix] = hit ? maxX : 0.0f;
                        if (hit) {
                            const double lvl = t.level_tf(maxX);
                            out.luminance.data[pix] = static_cast<float>(t.luminanceAtLevel(lvl));
                            if (chroma) {
                                out.a_star.data[pix] = static_cast<float>(t.a_star.at(maxX));
                                out.b_star.data[pix] = static_cast<float>(t.b_star.at(maxX));
                            }
                        }
                    }
                    if (chroma && !isMax && wsum > 0) {
                        out.a_star.data[pix] = static_cast<float>(wa / wsum);
                        out.b_star.data[pix] = static_cast<float>(wb / wsum);
                    }
                }
                const int done = ++rowsDone;
                if (s.progress) {  // from whichever thread finished the row, one call at a time
                    std::lock_guard lock(progressMutex);
                    if (!s.progress(double(done) / H, "render")) cancelled = true;
                }
            }
            samplesTotal += samples;
            skippedTotal += skipped;
        }
    });
    if (cancelled) throw Cancelled();

    if (isSum) sumToLuminance(sumAcc, t, out);
    out.samples = samplesTotal;
    out.skipped_samples = skippedTotal;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.cpu_seconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    return out;
}

}  // namespace hdrvr
