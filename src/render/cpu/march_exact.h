#pragma once
// The exact march of one ray: every step of Δs (the last one shorter), cut at the planes through voxel
// centres with Split, sampled at its midpoint or pre-integrated (Preint) between its ends, with
// padding, chroma, Phong shading and focus+context (Rich), over the macro cells with empty-space
// skipping when the scene has them. The cell and step marches (march_cells.h, march_steps.h) take
// the common cases faster; this one takes every case and is what they must reproduce.
//
// Rich = per-sample work beyond the operand (chroma, shading, context): the DVR integral then keeps
// the transmittance T per step; otherwise DVR only needs the optical depth τ = Σ σ·Δs, since
// Σ_k T_k α_k = 1 − Π_k (1 − α_k) = 1 − e^(−τ) exactly (the emission is one colour), so no
// exponential is taken per sample. Header-only, instantiated with the tile caster.
#include "render/cpu/cell_skip.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hdrvr::cpu {

template <OperatorKind Kind, bool Preint, bool Split, bool Rich>
struct ExactMarch {
    static constexpr bool isDvr = Kind == OperatorKind::Dvr, isMax = Kind == OperatorKind::Max;
    static constexpr double inf = std::numeric_limits<double>::infinity();

    const Scene& S;
    const RenderTables& t;
    const Volume& vol;
    const Grid& g;
    const Ray& ray;
    Counters& n;
    const Vec3& o;   // the ray in voxel coordinates: o + tt·dv, tt in mm
    const Vec3& dv;
    const double t0, t1;      // where it enters and leaves the voxel box
    const std::int64_t nSeg;  // steps: nSeg − 1 of h, the last one ends at t1
    const double h = S.h, invH = 1.0 / S.h;

    ExactMarch(const Scene& scene, const Grid& operand, const Ray& r, Counters& counters, const Vec3& origin,
               const Vec3& direction, double tIn, double tOut, std::int64_t steps)
        : S(scene), t(*scene.t), vol(*scene.vol), g(operand), ray(r), n(counters), o(origin), dv(direction), t0(tIn),
          t1(tOut), nSeg(steps) {}

    // The ray's result (the cell and step marches write acc, maxX and hit too).
    double acc = 0;                   // DVR (not Rich): optical depth τ; sum: the line integral
    double T = 1, I = 0;              // DVR, Rich: transmittance and emission
    double wsum = 0, wa = 0, wb = 0;  // chroma weights
    float maxX = -std::numeric_limits<float>::infinity();
    bool hit = false;
    // Pre-integration: the front sample of the next piece and its antiderivative.
    bool haveFront = false;
    float xf = 0;
    double Ff = 0;
    // Split: trilinear interpolation is only C0 across the planes through voxel centres (integer
    // coordinates): every step is cut there, so each piece lies in one cell, where the field along the
    // ray is a smooth cubic. The next crossing per axis and the distance between crossings.
    double tNext[3] = {inf, inf, inf}, tStep[3] = {inf, inf, inf};

    HDRVR_HOT_INLINE void pos(double tt, Vec3& p) const {
        for (int d = 0; d < 3; ++d) p[d] = o[d] + tt * dv[d];
    }
    HDRVR_HOT_INLINE float sampleAt(const Grid& grid, double tt) const {
        return grid.sample(o[0] + tt * dv[0], o[1] + tt * dv[1], o[2] + tt * dv[2]);
    }
    HDRVR_HOT_INLINE bool padAt(double tt) const {
        return S.pad && S.fields->isPaddingAt(o[0] + tt * dv[0], o[1] + tt * dv[1], o[2] + tt * dv[2]);
    }
    // The shading table's level for TF level `lvl` at tt: value-field normals by central differences
    // at ±1 voxel, headlight, two-sided Phong (volume_renderer.h, Shading).
    double shadeAt(double tt, double lvl) const {
        Vec3 p, nrm{0, 0, 0};
        pos(tt, p);
        for (int d = 0; d < 3; ++d) {
            Vec3 a = p, b = p;
            a[d] -= 1;
            b[d] += 1;
            const double gd = (double(S.gv->sample(b[0], b[1], b[2])) - S.gv->sample(a[0], a[1], a[2])) * 0.5 * S.inv[d];
            for (int e = 0; e < 3; ++e) nrm[e] += gd * vol.axis[d][e];
        }
        const double len = std::sqrt(dot(nrm, nrm));
        if (!(len > 0)) return 1.0;
        const double nl = std::abs(dot(nrm, ray.dir)) / len;
        const double f = std::min(1.0, S.sh.ambient + S.sh.diffuse * nl + S.sh.specular * std::pow(nl, S.sh.shininess));
        return S.shade->at(lvl, f);
    }

    HDRVR_HOT_INLINE void syncPlanes(double tt) {
        for (int d = 0; d < 3; ++d) {
            if (std::abs(dv[d]) < 1e-12 || vol.dims[d] == 1) continue;
            const double pd = o[d] + tt * dv[d];
            const double next = dv[d] > 0 ? floorFast(pd) + 1 : ceilFast(pd) - 1;
            tNext[d] = tt + (next - pd) / dv[d];
            tStep[d] = 1.0 / std::abs(dv[d]);
        }
    }

    // One piece [a, b]: returns true when the ray terminates early.
    bool piece(double a, double b, bool planeAtB) {
        const double ds = b - a, mid = 0.5 * (a + b);
        ++n.samples;
        const bool pad = padAt(mid);
        if constexpr (isMax) {
            if (!pad) {
                float xv = sampleAt(g, mid);
                if (Split && planeAtB) {  // the kink itself: where a maximum between cells sits
                    xv = std::max(xv, sampleAt(g, b));
                    ++n.samples;
                }
                if (!hit || xv > maxX) maxX = xv;
                hit = true;
            }
            return false;
        } else {
            double q = 0, qa = 0, qb = 0, xmid = 0;
            if constexpr (Preint) {
                if (!haveFront) {
                    xf = sampleAt(g, a);
                    Ff = t.quantity_integral.at(xf);
                }
                const float xb = sampleAt(g, b);
                const double Fb = t.quantity_integral.at(xb);
                if (!pad) {
                    q = t.quantity_integral.mean(xf, Ff, xb, Fb);
                    if (Rich && S.chroma && q > 0) {
                        qa = t.qa_integral.mean(xf, xb) / q;
                        qb = t.qb_integral.mean(xf, xb) / q;
                    }
                    xmid = 0.5 * (double(xf) + xb);
                }
                xf = xb;
                Ff = Fb;
                haveFront = true;
            } else if (!pad) {
                xmid = sampleAt(g, mid);
                q = t.quantity.at(xmid);
                if (Rich && S.context && !(q > 0)) q = t.context_quantity.at(sampleAt(*S.gg, mid));
                if (Rich && S.chroma) {
                    qa = t.a_star.at(xmid);
                    qb = t.b_star.at(xmid);
                }
            }
            if constexpr (!Rich) {
                acc += q * ds;
                return isDvr && acc > S.tauStop;
            } else {
                if (!(q > 0)) return false;
                const double m = S.shading ? shadeAt(mid, t.level.at(xmid)) : 1.0;
                const double alpha = isDvr ? -std::expm1(-q * ds) : 0.0;  // exact for any Δs
                const double wgt = isDvr ? T * alpha * m : q * ds * m;
                if (isDvr) {
                    I += wgt;
                    T *= 1.0 - alpha;
                } else {
                    acc += wgt;
                }
                if (S.chroma) {
                    wsum += wgt;
                    wa += wgt * qa;
                    wb += wgt * qb;
                }
                return isDvr && T < S.eps;
            }
        }
    }

    // Step k = [t0 + k·h, min(t0 + (k+1)·h, t1)], cut at the voxel-centre planes with Split.
    // Steps kFrom … kTo − 1, all of length h, no padding, no cuts, nothing but the operand: the
    // same arithmetic as piece(), without its per-sample branches. Leaves k = where it stopped.
    bool uniformSteps(std::int64_t& k, std::int64_t kTo) {
        const std::int64_t kFrom = k;
        n.samples += std::uint64_t(kTo - kFrom);
        const double tm = t0 + (double(kFrom) + 0.5) * h;
        double px = o[0] + tm * dv[0], py = o[1] + tm * dv[1], pz = o[2] + tm * dv[2];
        const double sx = h * dv[0], sy = h * dv[1], sz = h * dv[2];
        if constexpr (isMax) {
            float m = maxX;
            for (std::int64_t kk = kFrom; kk < kTo; ++kk, px += sx, py += sy, pz += sz) m = std::max(m, g.sample(px, py, pz));
            maxX = m;
            hit = true;
            k = kTo;
            return false;
        } else {
            if constexpr (Preint) {
                px += 0.5 * sx;  // the back end of each step
                py += 0.5 * sy;
                pz += 0.5 * sz;
                if (!haveFront) {
                    xf = sampleAt(g, t0 + double(kFrom) * h);
                    Ff = t.quantity_integral.at(xf);
                    haveFront = true;
                }
            }
            for (std::int64_t kk = kFrom; kk < kTo; ++kk, px += sx, py += sy, pz += sz) {
                double q;
                if constexpr (Preint) {
                    const float xb = g.sample(px, py, pz);
                    const double Fb = t.quantity_integral.at(xb);
                    q = t.quantity_integral.mean(xf, Ff, xb, Fb);
                    xf = xb;
                    Ff = Fb;
                } else {
                    q = t.quantity.at(g.sample(px, py, pz));
                }
                acc += q * h;
                if (isDvr && acc > S.tauStop) {
                    n.samples -= std::uint64_t(kTo - kk - 1);
                    k = kk + 1;
                    return true;
                }
            }
            k = kTo;
            return false;
        }
    }

    bool step(std::int64_t k) {
        const double ta = t0 + double(k) * h, tb = std::min(t0 + double(k + 1) * h, t1);
        double a = ta;
        if constexpr (Split) {
            for (;;) {
                int axis = 0;
                if (tNext[1] < tNext[axis]) axis = 1;
                if (tNext[2] < tNext[axis]) axis = 2;
                if (!(tNext[axis] < tb - 1e-9 * h)) break;
                const double b = std::max(a, tNext[axis]);
                tNext[axis] += tStep[axis];
                if (b - a > 1e-9 * h) {
                    if (piece(a, b, true)) return true;
                } else if constexpr (isMax) {
                    // A crossing on the step boundary (every one, in axis-aligned views): no
                    // piece before it, but its kink sample still counts.
                    ++n.samples;
                    if (!padAt(b)) {
                        const float xv = sampleAt(g, b);
                        if (!hit || xv > maxX) maxX = xv;
                        hit = true;
                    }
                }
                a = b;
            }
        }
        return piece(a, tb, false);
    }

    // March the ray. Max: cells whose maximum is ≤ `guess` are skipped too; the result is exact
    // whenever it comes out above the guess (the true maximum lies in a cell whose max ≥ it).
    void march(float guess) {
        acc = 0;
        T = 1;
        I = 0;
        wsum = wa = wb = 0;
        maxX = -std::numeric_limits<float>::infinity();
        hit = haveFront = false;
        if constexpr (Split) syncPlanes(t0);
        std::int64_t k = 0;
        bool done = false;
        if (!S.mc) {
            for (; k < nSeg && !done; ++k) done = step(k);
            return;
        }
        // Empty-space skipping: walk the macro cells along the ray (a 3D DDA, Amanatides & Woo
        // 1987); every step that overlaps a cell with something to integrate is evaluated whole, so
        // the image is the one without skipping (a skipped step lies in empty cells only, and a
        // cell's min/max include the voxels its trilinear samples read).
        // DVR/sum also jump across runs of empty cells: a cell at Chebyshev distance r + 1 from the
        // nearest non-empty cell is the centre of an empty cube of 2r + 1 cells, which the ray leaves
        // at a point computed directly (distance-field skipping, as in Cohen & Sheffer 1994).
        const MacroCells& M = *S.mc;
        const CellSkip<Kind> skip{S};
        const double B = M.block, invB = 1.0 / B;
        // Cell bookkeeping only decides what is skipped (conservatively, with the cells' one-voxel
        // border), never where samples are: reciprocals are fine here.
        const double invDv[3] = {1.0 / dv[0], 1.0 / dv[1], 1.0 / dv[2]};
        int c[3], dir[3];
        double tMaxC[3], tDeltaC[3];
        auto enter = [&](double tt) {  // the cell holding the ray at tt, and where it leaves it
            for (int d = 0; d < 3; ++d) {
                const double pe = o[d] + tt * dv[d];
                // Truncation is the floor here: pe ≥ −0.5 inside the box (and the clamp catches rounding).
                c[d] = std::clamp(static_cast<int>((pe + 0.5) * invB), 0, M.cells[d] - 1);
                if (std::abs(dv[d]) < 1e-300) {
                    dir[d] = 0;
                    tMaxC[d] = tDeltaC[d] = inf;
                } else {
                    dir[d] = dv[d] > 0 ? 1 : -1;
                    const double plane = (dv[d] > 0 ? c[d] + 1 : c[d]) * B - 0.5;
                    tMaxC[d] = tt + (plane - pe) * invDv[d];
                    tDeltaC[d] = B * std::abs(invDv[d]);
                }
            }
        };
        enter(t0);
        double tEnter = t0;
        for (;;) {
            // The axis whose cell plane comes first, and where: selected without branches (it is
            // random) and without a load that depends on the selection.
            const double txy = std::min(tMaxC[0], tMaxC[1]), tPlane = std::min(txy, tMaxC[2]);
            const int axis = tMaxC[2] < txy ? 2 : (tMaxC[1] < tMaxC[0] ? 1 : 0);
            const double tExit = std::min(tPlane, t1);
            const size_t ci = M.index(c[0], c[1], c[2]);
            // Max: the bound a cell's maximum must beat (the maximum so far, at least the guess).
            const float bound = isMax ? (hit ? std::max(maxX, guess) : guess) : 0.0f;
            const bool contributes = skip.contributes(ci, bound);
            if (!contributes) {
                // A box of empty cells around this one, if there is one, is left in one jump.
                int lo[3];
                if (const int size = skip.box(ci, c, lo, bound); size > 0) {
                    const double tJump = boxExit(lo, size, B, o, invDv, dir);
                    if (!(tJump < t1)) break;
                    if (tJump > tExit && tJump > tEnter) {
                        tEnter = tJump;
                        enter(tJump);
                        continue;
                    }
                }
            } else {
                // (Truncation = floor for tEnter ≥ t0; the max() catches rounding below t0.)
                const auto kIn = std::max<std::int64_t>(0, static_cast<std::int64_t>((tEnter - t0) * invH));
                if (kIn > k) {
                    n.skipped += std::uint64_t(std::min(kIn, nSeg) - k);
                    k = kIn;
                    haveFront = false;
                    if constexpr (Split) syncPlanes(t0 + double(k) * h);
                }
                if constexpr (!Split && !Rich) {
                    if (!S.pad) {
                        // The full-length steps that start in this cell, in one tight loop.
                        std::int64_t kTo = std::min<std::int64_t>(nSeg - 1, static_cast<std::int64_t>((tExit - t0) * invH) + 1);
                        while (kTo > k && !(t0 + double(kTo - 1) * h < tExit)) --kTo;
                        if (kTo > k) done = uniformSteps(k, kTo);
                    }
                }
                for (; !done && k < nSeg && t0 + double(k) * h < tExit;) {
                    done = step(k++);
                    if (done) break;
                }
            }
            if (done || k >= nSeg || !(tPlane < t1)) break;
            tEnter = tPlane;
            c[axis] += dir[axis];
            if (c[axis] < 0 || c[axis] >= M.cells[axis]) break;
            tMaxC[axis] = tPlane + tDeltaC[axis];
        }
        if (!done && k < nSeg) n.skipped += std::uint64_t(nSeg - k);
    }
};

}  // namespace hdrvr::cpu
