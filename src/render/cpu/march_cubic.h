#pragma once
// The cubic march: each voxel cell a ray crosses is taken whole, from the cubic that trilinear
// interpolation is along a straight line inside one cell. Max takes the cubic's exact maximum over
// the piece (its ends and the roots of its derivative), or, with a step, the largest of the split
// step march's samples in the piece, looked for only where that maximum beats the ray's so far;
// DVR and sum pre-integrate the TF over sub-pieces of the cubic, as many as its distance from its
// chord asks for. Empty-space skipping as in the cell march, then per voxel cell from the range of
// its eight corners. Header-only, instantiated with the tile caster.
#include "render/cpu/cell_skip.h"
#include "render/cpu/cubic_batch.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hdrvr::cpu {

// f(s) = k0 + k1·s + k2·s² + k3·s³: trilinear interpolation in one cell along a line whose cell
// fractions are u0 + su·s, v0 + sv·s, w0 + sw·s.
struct CellCubic {
    double k0 = 0, k1 = 0, k2 = 0, k3 = 0;
    HDRVR_HOT_INLINE double at(double s) const { return k0 + s * (k1 + s * (k2 + s * k3)); }
    // The largest value over [0, L]: the ends and the interior roots of f′ = k1 + 2k2·s + 3k3·s².
    HDRVR_HOT_INLINE double maxOn(double L) const {
        double m = std::max(k0, at(L));
        const double a = 3 * k3, b = 2 * k2, c = k1;
        auto test = [&](double s) {
            if (s > 0 && s < L) m = std::max(m, at(s));
        };
        if (std::abs(a) < 1e-12 * (std::abs(b) + std::abs(c)) || a == 0) {
            if (b != 0) test(-c / b);
        } else {
            const double disc = b * b - 4 * a * c;
            if (disc >= 0) {
                // The root without cancellation, then the other from the product c/a (Press et al.,
                // Numerical Recipes §5.6).
                const double qq = -0.5 * (b + std::copysign(std::sqrt(disc), b));
                if (qq != 0) {
                    test(qq / a);
                    test(c / qq);
                } else {
                    test(0.0);
                }
            }
        }
        return m;
    }
    // How far f can be from its chord over [0, L]: f(s) − chord(s) = s(s − L)(k2 + k3(s + L)).
    HDRVR_HOT_INLINE double chordDeviation(double L) const { return 0.25 * L * L * std::max(std::abs(k2 + k3 * L), std::abs(k2 + 2 * k3 * L)); }
};

// The cell's eight corners (p: the lower one; ox, oy, oz: offsets to the upper ones) as the
// coefficients of f = c000 + A·u + B·v + C·w + D·uv + E·uw + F·vw + G·uvw, and the cubic along a line.
struct CellCorners {
    float c000, A, B, C, D, E, F, G, lo, hi;
    HDRVR_HOT_INLINE CellCorners(const float* p, size_t ox, size_t oy, size_t oz) {
        const float a0 = p[0], a1 = p[ox], a2 = p[oy], a3 = p[oy + ox], a4 = p[oz], a5 = p[oz + ox], a6 = p[oz + oy], a7 = p[oz + oy + ox];
        lo = std::min(std::min(std::min(a0, a1), std::min(a2, a3)), std::min(std::min(a4, a5), std::min(a6, a7)));
        hi = std::max(std::max(std::max(a0, a1), std::max(a2, a3)), std::max(std::max(a4, a5), std::max(a6, a7)));
        c000 = a0;
        A = a1 - a0;
        B = a2 - a0;
        C = a4 - a0;
        D = a3 - a2 - a1 + a0;
        E = a5 - a4 - a1 + a0;
        F = a6 - a4 - a2 + a0;
        G = a7 - a6 - a5 - a3 + a4 + a2 + a1 - a0;
    }
    HDRVR_HOT_INLINE CellCubic along(double u0, double su, double v0, double sv, double w0, double sw) const {
        CellCubic k;
        k.k0 = c000 + A * u0 + B * v0 + C * w0 + D * u0 * v0 + E * u0 * w0 + F * v0 * w0 + G * u0 * v0 * w0;
        k.k1 = A * su + B * sv + C * sw + D * (u0 * sv + v0 * su) + E * (u0 * sw + w0 * su) + F * (v0 * sw + w0 * sv) +
               G * (u0 * v0 * sw + u0 * w0 * sv + v0 * w0 * su);
        k.k2 = D * su * sv + E * su * sw + F * sv * sw + G * (u0 * sv * sw + v0 * su * sw + w0 * su * sv);
        k.k3 = G * su * sv * sw;
        return k;
    }
};

// The voxel cells a ray crosses over [ta, tb), in order. Along each axis the cells are those between
// the planes through voxel centres, plus the half-voxel margins at the volume's faces (where
// clamp-to-edge holds the coordinate at the first or last centre: the fraction is then constant).
// `visit(p, t, L, fractions, cellIndex)` gets the cell's lower corner p, the piece's start t and
// length L, a callable `fractions(f0, fs)` that gives the cell fractions at t and their change per
// mm (asked only for the cells the visitor evaluates), and one `cellIndex(ix, iy, iz)` that gives
// the cell's index per axis (−1 and n − 1: the margins; as the SIMD walk's cells carry them,
// cubic_batch.h, which is tested against this walk); returning true stops the walk.
template <class Visit>
HDRVR_HOT_INLINE bool walkVoxelCells(const Grid& g, const Vec3& o, const Vec3& dv, double ta, double tb, Visit&& visit) {
    const double inf = std::numeric_limits<double>::infinity();
    const int nTop[3] = {int(g.xmax), int(g.ymax), int(g.zmax)};  // n − 1: the last cell index (a margin)
    const int base[3] = {g.imax, g.jmax, g.kmax};
    const std::ptrdiff_t axisStride[3] = {1, std::ptrdiff_t(g.sy), std::ptrdiff_t(g.sz)};
    // Per axis: the cell index, the next plane's ray parameter and the distance between planes, the
    // direction. Beyond the last plane inside the voxel box the next one lies outside it, past tb:
    // no sentinel is needed. Scalars, not arrays indexed by the axis: the walk's critical path
    // then stays in registers.
    int ic[3], dir[3];
    double tn[3], ts[3];
    const double tm = ta + 1e-9 * (tb - ta);  // (the cell the piece starts in, not the one it ends at)
    size_t off = 0;
    for (int d = 0; d < 3; ++d) {
        const double x = o[d] + tm * dv[d];
        ic[d] = std::clamp(static_cast<int>(floorFast(x)), -1, nTop[d]);
        off += size_t(std::clamp(ic[d], 0, base[d])) * size_t(axisStride[d]);
        if (nTop[d] == 0 || std::abs(dv[d]) < 1e-300) {
            dir[d] = 0;
            tn[d] = ts[d] = inf;
            continue;
        }
        dir[d] = dv[d] > 0 ? 1 : -1;
        ts[d] = 1.0 / std::abs(dv[d]);
        tn[d] = ((dir[d] > 0 ? ic[d] + 1 : ic[d]) - o[d]) / dv[d];
    }
    const float* p = g.d + off;
    int icx = ic[0], icy = ic[1], icz = ic[2];
    double tx = tn[0], ty = tn[1], tz = tn[2];
    const double sx = ts[0], sy = ts[1], sz = ts[2];
    const int dx = dir[0], dy = dir[1], dz = dir[2];
    const std::ptrdiff_t px = dx * axisStride[0], py = dy * axisStride[1], pz = dz * axisStride[2];
    const unsigned bx = unsigned(base[0]), by = unsigned(base[1]), bz = unsigned(base[2]);
    double t = ta;
    for (;;) {
        const double txy = std::min(tx, ty), tPlane = std::min(txy, tz);
        const double te = std::min(tPlane, tb);
        if (te > t) {
            auto fractions = [&, icx, icy, icz](double f0[3], double fs[3]) HDRVR_HOT_LAMBDA {
                const int c[3] = {icx, icy, icz};
                for (int d = 0; d < 3; ++d) {
                    const int i0 = std::clamp(c[d], 0, base[d]);  // the corner base p points at
                    if (nTop[d] == 0 || c[d] < 0) {
                        f0[d] = 0;  // a one-voxel axis, or the low margin: held at the first centre
                        fs[d] = 0;
                    } else if (c[d] >= nTop[d]) {
                        f0[d] = 1;  // the high margin: held at the last centre
                        fs[d] = 0;
                    } else {
                        f0[d] = o[d] + t * dv[d] - i0;
                        fs[d] = dv[d];
                    }
                }
            };
            auto cellIndex = [icx, icy, icz](std::int32_t& ix, std::int32_t& iy, std::int32_t& iz) HDRVR_HOT_LAMBDA {
                ix = icx;
                iy = icy;
                iz = icz;
            };
            if (visit(p, t, te - t, fractions, cellIndex)) return true;
        }
        if (!(tPlane < tb)) return false;
        t = std::max(t, tPlane);
        // Cross the nearest plane, without branches (the axis is as good as random): the corner base
        // moves with the cell except into or out of a margin.
        const bool cz = tz < txy, cy = !cz && ty < tx, cx = !cz && !cy;
        const int nz = icz + dz, ny = icy + dy, nx = icx + dx;
        const std::ptrdiff_t mz = (unsigned(icz) <= bz && unsigned(nz) <= bz) ? pz : 0;
        const std::ptrdiff_t my = (unsigned(icy) <= by && unsigned(ny) <= by) ? py : 0;
        const std::ptrdiff_t mx = (unsigned(icx) <= bx && unsigned(nx) <= bx) ? px : 0;
        p += cz ? mz : (cy ? my : mx);
        icz = cz ? nz : icz;
        icy = cy ? ny : icy;
        icx = cx ? nx : icx;
        tz = cz ? tz + sz : tz;
        ty = cy ? ty + sy : ty;
        tx = cx ? tx + sx : tx;
    }
}

// The largest of the samples the split step march takes (march_exact.h, ExactMarch::step with
// Split: steps t0 + j·h over the ray's [t0, t1], cut where they cross the planes through voxel
// centres, each piece sampled at its midpoint and each plane crossed inside a step) that fall in one
// piece [ts, ts + L] of the voxel cell ci (the walk's indices, margins −1 and n − 1), k the cubic from
// ts; −∞ where none does. A piece of the split march lies inside one voxel cell, so the cell's own
// planes and the step grid give every sample in it; a midpoint or a plane outside [ts, ts + L] is
// another piece's. (The SIMD kernels' copy: cubic_batch_kernel.h.)
HDRVR_HOT_INLINE double splitSamplesMax(const Grid& g, const Vec3& o, const Vec3& dv, const CellCubic& k, double ts, double L,
                                        const std::int32_t ci[3], double t0, double t1, double h) {
    const int nTop[3] = {int(g.xmax), int(g.ymax), int(g.zmax)};
    // Where the ray enters and leaves the voxel cell: its planes (not those of the margins, which
    // lie outside the box), or the box's ends.
    double lb = t0, ub = t1;
    for (int d = 0; d < 3; ++d) {
        if (nTop[d] == 0 || std::abs(dv[d]) < 1e-12) continue;  // (the split march's planes: syncPlanes)
        const int cIn = dv[d] > 0 ? ci[d] : ci[d] + 1, cOut = dv[d] > 0 ? ci[d] + 1 : ci[d];
        if (cIn >= 0 && cIn <= nTop[d]) lb = std::max(lb, (cIn - o[d]) / dv[d]);
        if (cOut >= 0 && cOut <= nTop[d]) ub = std::min(ub, (cOut - o[d]) / dv[d]);
    }
    const double te = ts + L;
    double best = -std::numeric_limits<double>::infinity();
    if (ub < t1 && ub <= te + 1e-9 * h) best = k.at(ub - ts);  // the plane it leaves by
    double a = lb;
    for (double j = std::floor((lb - t0) / h) + 1;; ++j) {
        const double gj = t0 + j * h, b = std::min(gj, ub), mid = 0.5 * (a + b);
        if (mid >= te) break;
        if (mid >= ts) best = std::max(best, k.at(mid - ts));
        if (!(gj < ub)) break;
        a = b;
    }
    return best;
}

// The cubic march over [t0, t1]; returns the pieces evaluated, leaves what marchFast does.
template <OperatorKind Kind>
std::uint64_t marchCubic(const Scene& S, const Grid& g, const Vec3& o, const Vec3& dv, double t0, double t1, float guess,
                         double& accOut, float& maxOut, bool& hitOut) {
    constexpr bool isMax = Kind == OperatorKind::Max, isDvr = Kind == OperatorKind::Dvr;
    const MacroCells& M = *S.mc;
    const CellSkip<Kind> skip{S};
    const IntegralTable& Q = S.t->quantity_integral;
    const double tauStop = S.tauStop, devTol = S.cubicDeviation;
    // DVR/sum: what the macro cells of constant integrand add (S.macroFlat), apart from the voxel
    // cells' sum (whose DVR tolerance then takes only the optical depth of those in front of
    // them, never more), and where the voxel cells' sum stops (tauStop less it).
    double flatAcc = 0, stopAt = tauStop;
    bool flatHit = false;
    const float* macroFlat = isMax ? nullptr : S.macroFlat;
    const float nzLo = S.nonzeroLo, nzHi = S.nonzeroHi;
    const double inf = std::numeric_limits<double>::infinity();
    double acc = 0;
    double maxX = -inf;
    float bound = guess;
    bool hit = false, done = false;
    std::uint64_t pieces = 0;
    const size_t ox = g.ox, oy = g.oy, oz = g.oz;
    const CellMaxBytes* cmb = S.cellMax;
    int qBelow = isMax ? cmb->below(bound) : 0;
    // A point of the cubic: the operand, the integrand's antiderivative there (IntegralTable::at,
    // with the reciprocal of the node spacing: its division sat on the critical path of every
    // piece), the integrand and the table's slope (0 beyond the nodes). As the kernels' pointAt.
    struct Point {
        double x, F, q, slope;
    };
    const double x0 = Q.x0, invDx = 1.0 / Q.dx, lastNode = double(Q.F.size() - 1);
    const auto pointAt = [&](double x) HDRVR_HOT_LAMBDA {
        const double u = (x - x0) * invDx;
        if (!(u > 0)) return Point{x, Q.F.front() + (x - x0) * Q.q.front(), Q.q.front(), 0.0};
        if (u >= lastNode) return Point{x, Q.F.back() + (x - (x0 + Q.dx * lastNode)) * Q.q.back(), Q.q.back(), 0.0};
        const size_t i = static_cast<size_t>(u);
        const double f = u - double(i), dq = double(Q.q[i + 1]) - Q.q[i];
        return Point{x, Q.F[i] + Q.dx * (Q.q[i] * f + dq * f * f * 0.5), Q.q[i] + f * dq, dq * invDx};
    };
    // One sub-piece [sa, sa + ds] of the cubic k, from a to b: ds times the integrand's mean over
    // the chord (exact for the table; where the operand barely changes the quotient is all
    // rounding, and the integrand's value stands for it), plus the first- and second-order terms of
    // the cubic's distance g from the chord (Taylor's in the operand about the chord): σ′ ∫ g ds,
    // σ′ the integrand's mean slope along the chord (where it barely moves, the table's at b) with
    // its change from a to b (the table's slopes there, `bend`) spread linearly along the chord, and
    // ½ σ″ ∫ g² ds, σ″ = bend over the chord (no bend where the chord spans less than a node, or
    // within the table's float rounding: slopeNoise). The sub-piece's own cubic has
    // c2 = k2 + 3 k3 sa and k3 for s² and s³; for g(s) = s(s − ds)(c2 + k3 (s + ds)) and e = k3 ds,
    // ∫ g = −ds³ (c2/6 + e/4), ∫ (s/ds − ½) g = −e ds³/120, ∫ g² = ds⁵ (c2²/30 + c2 e/10 + 8 e²/105).
    // (Without the terms the error is first order in the chord's distance; with the first, second.
    // The second takes the curvature a TF's knees put into the table. For about the same worst error
    // on the 512×512×400 phantom the sub-pieces may be within ¼ TF node of their chords without
    // the terms, 1 with the first, 2 with both: cpu_raycaster.cpp.)
    const double flatDx = 1e-6 * Q.dx, secantDx = 0.5 * Q.dx, slopeNoise = S.cubicTables.slopeNoise;
    const auto subPiece = [&](const Point& a, const Point& b, double ds, double sa, const CellCubic& k) HDRVR_HOT_LAMBDA {
        const double d = b.x - a.x, ad = std::abs(d);
        const double mean = ad < flatDx ? 0.5 * (a.q + b.q) : (b.F - a.F) / d;
        const double slope = ad > secantDx ? (b.q - a.q) / d : b.slope;
        const double bend = b.slope - a.slope;
        const double ds2 = ds * ds, ds3 = ds2 * ds, c2 = k.k2 + 3 * k.k3 * sa, e = k.k3 * ds;
        const double gInt = -ds3 * (c2 * (1.0 / 6) + e * 0.25);
        double sum = mean * ds + slope * gInt;
        if (ad > Q.dx && std::abs(bend) > slopeNoise) {
            const double gTilt = e * ds3 * (-1.0 / 120), g2Int = ds3 * ds2 * (c2 * (c2 * (1.0 / 30) + e * 0.1) + e * e * (8.0 / 105));
            sum += bend * gTilt + 0.5 * bend / d * g2Int;
        }
        return sum;
    };
    double tLast = -inf;
    Point last{0, 0, 0, 0};
    // The batched march: each run of voxel cells walked and integrated by the SIMD kernels,
    // kCubicBatch cells at a time (cubic_batch.h); early termination looked at once a batch.
    const CubicWalkKernel kernel = S.cubicWalk;
    CubicBatch batch;
    batch.n = 0;
    CubicMarch batched{};
    batched.tol = devTol;
    batched.tauStop = tauStop;
    batched.dvr = isDvr ? 1 : 0;
    if constexpr (isMax) {
        batched.max = 1;
        batched.maxX = -inf;
        batched.bound = bound;
        batched.need = qBelow + 1;
        batched.t0 = t0;
        batched.t1 = t1;
        batched.h = S.cubicMaxStep;
    }
    const CubicRay ray{{o[0], o[1], o[2]}, {dv[0], dv[1], dv[2]}};
    const double hMax = S.cubicMaxStep;  // max: 0, the exact maximum; else the split march's samples at this step
    auto visit = [&](const float* p, double tStart, double L, auto&& fractions, auto&& cellIndex) HDRVR_HOT_LAMBDA {
        if constexpr (isMax) {
            // (A cell's values lie between its corners'.)
            if (int(cmb->q[size_t(p - g.d)]) <= qBelow) return false;
            const float hi = std::max(std::max(std::max(p[0], p[ox]), std::max(p[oy], p[oy + ox])),
                                      std::max(std::max(p[oz], p[oz + ox]), std::max(p[oz + oy], p[oz + oy + ox])));
            if (!(hi > bound)) return false;
            ++pieces;
            double f0[3], fs[3];
            fractions(f0, fs);
            const CellCubic k = CellCorners(p, ox, oy, oz).along(f0[0], fs[0], f0[1], fs[1], f0[2], fs[2]);
            double m = k.maxOn(L);
            if (hMax > 0) {
                // No sample in the piece can beat the bound where the cubic's maximum does not.
                if (!(m > double(bound))) return false;
                std::int32_t ci[3];
                cellIndex(ci[0], ci[1], ci[2]);
                m = splitSamplesMax(g, o, dv, k, tStart, L, ci, t0, t1, hMax);
                if (!(m > -inf)) return false;
            }
            maxX = std::max(maxX, m);
            hit = true;
            if (float(maxX) > bound) {
                bound = float(maxX);
                qBelow = cmb->below(bound);
            }
            return false;
        } else {
            const CellCorners cc(p, ox, oy, oz);
            // σ is zero outside [nzLo, nzHi]: a cell entirely outside adds nothing (exactly).
            if (!(cc.hi >= nzLo && cc.lo <= nzHi)) return false;
            ++pieces;
            hit = true;
            double f0[3], fs[3];
            fractions(f0, fs);
            const CellCubic k = cc.along(f0[0], fs[0], f0[1], fs[1], f0[2], fs[2]);
            // Sub-pieces: the chord's distance falls with their length squared. Behind an optical
            // depth τ an error in τ reaches the eye damped by e^−τ: DVR's tolerance grows with it
            // (1 + τ + τ²/2 ≤ e^τ keeps it conservative). A sum's error is never damped.
            const double dev = k.chordDeviation(L), tol = isDvr ? devTol * (1 + acc * (1 + 0.5 * acc)) : devTol;
            const int nSub = dev > tol ? std::min(kMaxSubPieces, static_cast<int>(std::ceil(std::sqrt(dev / tol)))) : 1;
            const double ds = L / nSub;
            // A piece that starts where the last one ended starts at its value (trilinear
            // interpolation is continuous across the planes): its antiderivative is known.
            // (Its value as the last piece left it, not the new cubic's k0: the pair (x, F(x)) must
            // match, or a short piece divides their rounding by its tiny change in x.)
            const bool continues = tStart == tLast;
            Point a = continues ? last : pointAt(k.k0);
            for (int i = 1; i <= nSub; ++i) {
                const Point b = pointAt(i == nSub ? k.at(L) : k.at(ds * i));
                acc += subPiece(a, b, ds, ds * (i - 1), k);
                a = b;
            }
            tLast = tStart + L;
            last = a;
            return isDvr && acc > stopAt;
        }
    };
    MacroWalk W(M, o, dv);
    // Runs of neighbouring macro cells that can contribute are walked in one go: a voxel cell across
    // their boundary stays one piece, and the walk is set up once per run.
    double tEnter = t0, runStart = -inf;
    const auto flush = [&](double tEnd) {
        bool stop = false;
        if (runStart > -inf) {
            if (!kernel.cells) {
                stop = walkVoxelCells(g, o, dv, runStart, tEnd, visit);
            } else {
                stop = kernel.cells(S.cubicTables, ray, runStart, tEnd, batch, batched);
                if constexpr (isMax) {
                    // The run's cells now: the bound they raise skips the macro cells ahead.
                    kernel.finish(S.cubicTables, ray, batch, batched);
                    bound = batched.bound;
                }
            }
        }
        runStart = -inf;
        return stop;
    };
    W.enter(t0);
    const double* tMax = W.tMax;
    for (;;) {
        const double txy = std::min(tMax[0], tMax[1]), tPlane = std::min(txy, tMax[2]);
        const int axis = tMax[2] < txy ? 2 : (tMax[1] < tMax[0] ? 1 : 0);
        if (skip.contributes(size_t(W.ci), bound)) {
            if (macroFlat && macroFlat[W.ci] > 0) {
                // The integrand is constant over the macro cell: q times the length inside it,
                // no voxel cell walked.
                if ((done = flush(std::min(tEnter, t1)))) break;
                const double len = std::min(tPlane, t1) - tEnter;
                if (len > 0) {
                    flatAcc += double(macroFlat[W.ci]) * len;
                    flatHit = true;
                }
                stopAt = batched.tauStop = tauStop - flatAcc;
                if (isDvr && (kernel.cells ? batched.acc : acc) > stopAt) {
                    done = true;
                    break;
                }
            } else if (runStart == -inf) {
                runStart = tEnter;
            }
        } else {
            if ((done = flush(std::min(tEnter, t1)))) break;
            if (const Jump j = jumpOut(skip, W, bound, tPlane, t1, tEnter); j != Jump::Step) {
                if (j == Jump::Leave) break;
                continue;
            }
        }
        if (!(tPlane < t1)) break;
        tEnter = tPlane;
        if (!W.advance(axis, tPlane)) break;
    }
    if (!done && !flush(t1) && kernel.finish) kernel.finish(S.cubicTables, ray, batch, batched);
    if (kernel.cells) {
        acc = batched.acc;
        pieces = batched.cells;
        hit = isMax ? batched.hit != 0 : batched.cells > 0;
        if constexpr (isMax) maxX = batched.maxX;
    }
    accOut = acc + flatAcc;
    maxOut = float(maxX);
    hitOut = hit || flatHit;
    return pieces;
}

}  // namespace hdrvr::cpu
