#pragma once
// The batched cubic march's walk and kernel, written once over a SIMD vocabulary V (lanes of doubles D, of
// 32-bit indices I, lane masks M), and included only by the translation units that define a V for
// their instruction set (cubic_batch_avx2.cpp, cubic_batch_avx512.cpp), each in an anonymous
// namespace: every instantiation then has internal linkage, and no code built for one instruction
// set can be linked into another's place. Nothing from the standard library is used here for the
// same reason. Per lane it does what the scalar march does per cell (march_cubic.h: CellCorners,
// CellCubic::along, chordDeviation, the sub-piece loop, IntegralTable::at and ::mean; for max
// CellCubic::maxOn and splitSamplesMax), and its walk lists the cells walkVoxelCells visits.
#include "render/cpu/cubic_batch.h"

namespace hdrvr::cpu::simd {

template <class V>
struct CubicBatchKernelOf {
    using D = typename V::D;
    using I = typename V::I;
    using M = typename V::M;

    // A point of a cell's cubic: the operand x, the integrand's antiderivative F there
    // (IntegralTable::at, with its linear continuation beyond the first and last node), the
    // integrand q and the table's slope dq/dx there (0 beyond the nodes).
    struct Point {
        D x, F, q, slope;
    };
    static inline Point pointAt(const CubicBatchTables& t, D x) {
        const D u = V::mul(V::sub(x, V::set1(t.x0)), V::set1(t.invDx));
        // (max(u, 0) first: a NaN becomes 0, so the index below stays inside the table.)
        const D uc = V::min(V::max(u, V::set1(0)), V::set1(t.lastNode - 1));
        const I i = V::toIndex(uc);
        const D f = V::sub(u, V::toDouble(i));
        D Fi, qi, qi1;
        V::nodesAt(t.F, t.qPairs, i, Fi, qi, qi1);
        const D dq = V::sub(qi1, qi);
        const D inside = V::add(Fi, V::mul(V::set1(t.dx), V::add(V::mul(qi, f), V::mul(V::mul(dq, V::mul(f, f)), V::set1(0.5)))));
        const D below = V::add(V::set1(t.F0), V::mul(V::sub(x, V::set1(t.x0)), V::set1(t.q0)));
        const D above = V::add(V::set1(t.FLast), V::mul(V::sub(x, V::set1(t.xLast)), V::set1(t.qLast)));
        const M low = V::notGt(u, V::set1(0)), high = V::ge(u, V::set1(t.lastNode));
        Point pt;
        pt.x = x;
        pt.F = V::blend(high, V::blend(low, inside, below), above);
        pt.q = V::blend(high, V::blend(low, V::add(qi, V::mul(f, dq)), V::set1(t.q0)), V::set1(t.qLast));
        pt.slope = V::blend(V::orMask(low, high), V::mul(dq, V::set1(t.invDx)), V::set1(0));
        return pt;
    }

    // The cell fractions along one axis at the pieces' starts t and their change per mm (the
    // scalar walk's `fractions`): held at the first or last centre in the margins and along an
    // axis of one voxel.
    static inline void fractions(const CubicBatchTables& tb, const CubicRay& r, int axis, D t, I index, D& f0, D& fs) {
        if (tb.nTop[axis] == 0) {
            f0 = fs = V::set1(0);
            return;
        }
        const D c = V::toDouble(index), dv = V::set1(r.dv[axis]);
        const D corner = V::min(V::max(c, V::set1(0)), V::set1(double(tb.base[axis])));
        const M low = V::lt(c, V::set1(0)), high = V::ge(c, V::set1(double(tb.nTop[axis])));
        const D f = V::sub(V::add(V::set1(r.o[axis]), V::mul(t, dv)), corner);
        f0 = V::blend(high, V::blend(low, f, V::set1(0)), V::set1(1));
        fs = V::blend(V::orMask(low, high), dv, V::set1(0));
    }

    // One sub-piece's share of the integral, where `live`: ds times the integrand's mean over the
    // chord from a to b (exact for the table), plus the first- and second-order terms of the cubic's
    // distance g from that chord (Taylor's in the operand about the chord): σ′ ∫ g ds, with σ′ the
    // integrand's mean slope along the chord (where it barely moves, the table's at b) and its change
    // from a to b (the table's slopes there) spread linearly along the chord, plus ½ σ″ ∫ g² ds, σ″
    // that change over the chord (no change where the chord spans less than a node, or within the
    // table's float rounding). `sa`: where the sub-piece starts on the cubic. As the scalar march's
    // subPiece (march_cubic.h).
    static inline D subPiece(const CubicBatchTables& t, M live, const Point& a, const Point& b, D ds, D sa, D k2, D k3) {
        const D d = V::sub(b.x, a.x), r = V::div(V::set1(1), d), ad = V::abs(d);
        D mean = V::mul(V::sub(b.F, a.F), r);
        // (Where the operand barely changes the quotient is all rounding: the integrand's value.)
        mean = V::blend(V::lt(ad, V::set1(1e-6 * t.dx)), mean, V::mul(V::set1(0.5), V::add(a.q, b.q)));
        const D slope = V::blend(V::gt(ad, V::set1(0.5 * t.dx)), b.slope, V::mul(V::sub(b.q, a.q), r));
        const D bend = V::sub(b.slope, a.slope);
        const M bends = V::andMask(V::gt(ad, V::set1(t.dx)), V::gt(V::abs(bend), V::set1(t.slopeNoise)));
        // The sub-piece's own cubic has k2 + 3 k3 sa and k3 for its s² and s³: g(s) = s(s − ds)(c2 + c3 (s + ds)).
        const D c2 = V::add(k2, V::mul(V::set1(3), V::mul(k3, sa)));
        D g, gTilt, g2;
        chordIntegrals(ds, c2, k3, g, gTilt, g2);
        // (Selected, not multiplied by a zero bend: where the chord has no length r is infinite.)
        const D second = V::blend(bends, V::set1(0), V::add(V::mul(bend, gTilt), V::mul(V::mul(V::mul(V::set1(0.5), bend), r), g2)));
        const D sum = V::add(V::mul(mean, ds), V::add(V::mul(slope, g), second));
        return V::blend(live, V::set1(0), sum);
    }
    // Over [0, ds], for g(s) = s(s − ds)(c2 + c3 (s + ds)) and e = c3 ds: ∫ g = −ds³ (c2/6 + e/4);
    // ∫ (s/ds − ½) g = −e ds³/120 (σ′ changing along the chord); ∫ g² = ds⁵ (c2²/30 + c2 e/10 + 8 e²/105).
    static inline void chordIntegrals(D ds, D c2, D c3, D& g, D& gTilt, D& g2) {
        const D ds2 = V::mul(ds, ds), ds3 = V::mul(ds2, ds), e = V::mul(c3, ds);
        g = V::sub(V::set1(0), V::mul(ds3, V::add(V::mul(c2, V::set1(1.0 / 6)), V::mul(e, V::set1(0.25)))));
        gTilt = V::mul(V::mul(e, ds3), V::set1(-1.0 / 120));
        const D quad = V::add(V::mul(c2, V::add(V::mul(c2, V::set1(1.0 / 30)), V::mul(e, V::set1(0.1)))), V::mul(V::mul(e, e), V::set1(8.0 / 105)));
        g2 = V::mul(V::mul(ds3, ds2), quad);
    }
    static inline D cubicAt(D k0, D k1, D k2, D k3, D s) { return V::add(k0, V::mul(s, V::add(k1, V::mul(s, V::add(k2, V::mul(s, k3)))))); }

    // The sub-pieces of one lane group's cells in lockstep: as many rounds as its cell with the most,
    // the others' lanes idle once theirs are done.
    static inline D subPiecesInLockstep(const CubicBatchTables& t, M act, D k0, D k1, D k2, D k3, D L, D ds, D nSub) {
        const int most = int(V::hmax(nSub));
        D sum = V::set1(0);
        Point a = pointAt(t, k0);
        for (int i = 1; i <= most; ++i) {
            const D vi = V::set1(double(i));
            const M live = V::andMask(act, V::le(vi, nSub));
            const Point b = pointAt(t, cubicAt(k0, k1, k2, k3, V::blend(V::eq(vi, nSub), V::mul(ds, vi), L)));
            sum = V::add(sum, subPiece(t, live, a, b, ds, V::mul(ds, V::set1(double(i - 1))), k2, k3));
            a = b;
        }
        return sum;
    }

    // The batch's cells of two or more sub-pieces, queued (V::kCompress): the cubic, the sub-piece
    // length and count, the cell's first point (its start) and its last (its end) with their
    // antiderivatives; with a lane group of dead entries (n = 0) after the last.
    struct Queue {
        double k0[kCubicBatch + 8], k1[kCubicBatch + 8], k2[kCubicBatch + 8], k3[kCubicBatch + 8];
        double ds[kCubicBatch + 8], n[kCubicBatch + 8];
        double xs[kCubicBatch + 8], Fs[kCubicBatch + 8], qs[kCubicBatch + 8], gs[kCubicBatch + 8];
        double xe[kCubicBatch + 8], Fe[kCubicBatch + 8], qe[kCubicBatch + 8], ge[kCubicBatch + 8];
    };
    // The queued cells' inner points with no lane idle but at the end: a lane takes the next cell as
    // soon as its own is done. Each round a lane evaluates its cell's next inner point and integrates
    // the sub-piece it closes, and at the last inner point the final sub-piece to the cell's end too.
    static inline D subPiecesRefilled(const CubicBatchTables& t, Queue& Q, int queued) {
        for (int i = queued; i < queued + V::N; ++i)
            Q.k0[i] = Q.k1[i] = Q.k2[i] = Q.k3[i] = Q.ds[i] = Q.n[i] = Q.xs[i] = Q.Fs[i] = Q.qs[i] = Q.gs[i] = Q.xe[i] = Q.Fe[i] =
                Q.qe[i] = Q.ge[i] = 0;
        D k0 = V::load(Q.k0), k1 = V::load(Q.k1), k2 = V::load(Q.k2), k3 = V::load(Q.k3);
        D ds = V::load(Q.ds), n = V::load(Q.n);
        Point a{V::load(Q.xs), V::load(Q.Fs), V::load(Q.qs), V::load(Q.gs)};
        Point e{V::load(Q.xe), V::load(Q.Fe), V::load(Q.qe), V::load(Q.ge)};
        int next = queued < V::N ? queued : V::N;
        const D zero = V::set1(0), one = V::set1(1);
        M alive = V::gt(n, zero);
        D sum = zero, i = one;
        while (V::any(alive)) {
            const D s = V::mul(ds, i);
            const Point b = pointAt(t, cubicAt(k0, k1, k2, k3, s));
            sum = V::add(sum, subPiece(t, alive, a, b, ds, V::sub(s, ds), k2, k3));
            i = V::add(i, one);
            const M done = V::andMask(alive, V::eq(i, n));
            sum = V::add(sum, subPiece(t, done, b, e, ds, s, k2, k3));
            a = b;
            if (!V::any(done)) continue;
            k0 = V::expand(k0, done, Q.k0 + next);
            k1 = V::expand(k1, done, Q.k1 + next);
            k2 = V::expand(k2, done, Q.k2 + next);
            k3 = V::expand(k3, done, Q.k3 + next);
            ds = V::expand(ds, done, Q.ds + next);
            n = V::expand(n, done, Q.n + next);
            a = Point{V::expand(a.x, done, Q.xs + next), V::expand(a.F, done, Q.Fs + next), V::expand(a.q, done, Q.qs + next),
                      V::expand(a.slope, done, Q.gs + next)};
            e = Point{V::expand(e.x, done, Q.xe + next), V::expand(e.F, done, Q.Fe + next), V::expand(e.q, done, Q.qe + next),
                      V::expand(e.slope, done, Q.ge + next)};
            i = V::blend(done, i, one);
            next += V::count(done);
            if (next > queued) next = queued;
            alive = V::gt(n, zero);
        }
        return sum;
    }

    // A lane group's eight corners (the batch's cells c … c + N − 1): each with its neighbour along x
    // in one 8-byte read where the operand's rows are contiguous.
    struct Corners {
        D a0, a1, a2, a3, a4, a5, a6, a7;
        D lo() const { return V::min(V::min(V::min(a0, a1), V::min(a2, a3)), V::min(V::min(a4, a5), V::min(a6, a7))); }
        D hi() const { return V::max(V::max(V::max(a0, a1), V::max(a2, a3)), V::max(V::max(a4, a5), V::max(a6, a7))); }
    };
    static inline void cornersOf(const CubicBatchTables& t, const CubicBatch& b, int c, Corners& a) {
        if (t.ox == 1) {
            V::pairsAt(t.d, b.off + c, 0, a.a0, a.a1);
            V::pairsAt(t.d, b.off + c, t.oy, a.a2, a.a3);
            V::pairsAt(t.d, b.off + c, t.oz, a.a4, a.a5);
            V::pairsAt(t.d, b.off + c, t.oz + t.oy, a.a6, a.a7);
        } else {
            const I p = V::loadIndex(b.off + c);
            const I pz = V::addIndex(p, t.oz);
            a.a0 = V::gatherQ(t.d, p), a.a1 = V::gatherQ(t.d, V::addIndex(p, t.ox));
            a.a2 = V::gatherQ(t.d, V::addIndex(p, t.oy)), a.a3 = V::gatherQ(t.d, V::addIndex(p, t.oy + t.ox));
            a.a4 = V::gatherQ(t.d, pz), a.a5 = V::gatherQ(t.d, V::addIndex(pz, t.ox));
            a.a6 = V::gatherQ(t.d, V::addIndex(pz, t.oy)), a.a7 = V::gatherQ(t.d, V::addIndex(pz, t.oy + t.ox));
        }
    }
    // The cubic along the ray from each cell's start (CellCorners::along, with the walk's fractions).
    static inline void cubicOf(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, int c, const Corners& a, D& k0, D& k1,
                               D& k2, D& k3) {
        const D A = V::sub(a.a1, a.a0), B = V::sub(a.a2, a.a0), C = V::sub(a.a4, a.a0);
        const D Dd = V::add(V::sub(V::sub(a.a3, a.a2), a.a1), a.a0), E = V::add(V::sub(V::sub(a.a5, a.a4), a.a1), a.a0);
        const D F = V::add(V::sub(V::sub(a.a6, a.a4), a.a2), a.a0);
        const D G = V::sub(V::add(V::add(V::add(V::sub(V::sub(V::sub(a.a7, a.a6), a.a5), a.a3), a.a4), a.a2), a.a1), a.a0);
        const D t0 = V::load(b.t + c);
        D u0, v0, w0, su, sv, sw;
        fractions(t, r, 0, t0, V::loadIndex(b.ix + c), u0, su);
        fractions(t, r, 1, t0, V::loadIndex(b.iy + c), v0, sv);
        fractions(t, r, 2, t0, V::loadIndex(b.iz + c), w0, sw);
        const D uv = V::mul(u0, v0), uw = V::mul(u0, w0), vw = V::mul(v0, w0);
        k0 = V::add(V::add(V::add(a.a0, V::mul(A, u0)), V::add(V::mul(B, v0), V::mul(C, w0))),
                    V::add(V::add(V::mul(Dd, uv), V::mul(E, uw)), V::add(V::mul(F, vw), V::mul(G, V::mul(uv, w0)))));
        k1 = V::add(V::add(V::add(V::mul(A, su), V::mul(B, sv)), V::add(V::mul(C, sw), V::mul(Dd, V::add(V::mul(u0, sv), V::mul(v0, su))))),
                    V::add(V::add(V::mul(E, V::add(V::mul(u0, sw), V::mul(w0, su))), V::mul(F, V::add(V::mul(v0, sw), V::mul(w0, sv)))),
                           V::mul(G, V::add(V::add(V::mul(uv, sw), V::mul(uw, sv)), V::mul(vw, su)))));
        k2 = V::add(V::add(V::mul(Dd, V::mul(su, sv)), V::mul(E, V::mul(su, sw))),
                    V::add(V::mul(F, V::mul(sv, sw)), V::mul(G, V::add(V::add(V::mul(u0, V::mul(sv, sw)), V::mul(v0, V::mul(su, sw))), V::mul(w0, V::mul(su, sv))))));
        k3 = V::mul(G, V::mul(su, V::mul(sv, sw)));
    }

    // The cubic's largest value over [0, L] (CellCubic::maxOn): its ends and the roots of its
    // derivative inside, the one without cancellation and the other from their product.
    static inline D cubicMax(D k0, D k1, D k2, D k3, D L) {
        const D zero = V::set1(0);
        D m = V::max(k0, cubicAt(k0, k1, k2, k3, L));
        const D a = V::mul(V::set1(3), k3), bq = V::add(k2, k2), c = k1;
        const M linear = V::orMask(V::lt(V::abs(a), V::mul(V::set1(1e-12), V::add(V::abs(bq), V::abs(c)))), V::eq(a, zero));
        const D disc = V::sub(V::mul(bq, bq), V::mul(V::mul(V::set1(4), a), c));
        const D sq = V::sqrt(V::max(disc, zero));
        const D qq = V::mul(V::set1(-0.5), V::add(bq, V::blend(V::lt(bq, zero), sq, V::sub(zero, sq))));  // copysign(sq, b)
        const D r1 = V::blend(linear, V::div(qq, a), V::div(V::sub(zero, c), bq));
        const D r2 = V::div(c, qq);
        const M two = V::andMask(V::notMask(linear), V::ge(disc, zero));
        const M ok1 = V::orMask(two, V::andMask(linear, V::notMask(V::eq(bq, zero))));
        const M in1 = V::andMask(ok1, V::andMask(V::gt(r1, zero), V::lt(r1, L)));
        const M in2 = V::andMask(two, V::andMask(V::gt(r2, zero), V::lt(r2, L)));
        m = V::max(m, V::blend(in1, m, cubicAt(k0, k1, k2, k3, V::blend(in1, zero, r1))));
        m = V::max(m, V::blend(in2, m, cubicAt(k0, k1, k2, k3, V::blend(in2, zero, r2))));
        return m;
    }

    // The largest of the samples the split step march takes (march_exact.h: steps t0 + j·h, their
    // pieces between the planes through voxel centres sampled at their midpoints, and the planes
    // themselves) that fall in one cell's piece [ts, ts + L] of the ray, f(s) = k0 + k1 s + k2 s² + k3 s³
    // from ts; −∞ where none does. As the scalar march's splitSamplesMax (march_cubic.h).
    static inline double splitSamplesMax(const CubicBatchTables& t, const CubicRay& r, const CubicMarch& m, double k0, double k1, double k2,
                                         double k3, double ts, double L, const std::int32_t ci[3]) {
        // Where the ray enters and leaves the voxel cell: its planes, or the box's ends.
        double lb = m.t0, ub = m.t1;
        for (int d = 0; d < 3; ++d) {
            const double dv = r.dv[d];
            if (t.nTop[d] == 0 || !(dv > 1e-12 || dv < -1e-12)) continue;
            const int cIn = dv > 0 ? ci[d] : ci[d] + 1, cOut = dv > 0 ? ci[d] + 1 : ci[d];
            if (cIn >= 0 && cIn <= t.nTop[d]) {
                const double x = (cIn - r.o[d]) / dv;
                lb = x > lb ? x : lb;
            }
            if (cOut >= 0 && cOut <= t.nTop[d]) {
                const double x = (cOut - r.o[d]) / dv;
                ub = x < ub ? x : ub;
            }
        }
        const auto f = [&](double s) { return k0 + s * (k1 + s * (k2 + s * k3)); };
        const double te = ts + L, h = m.h;
        double best = -__builtin_inf();
        if (ub < m.t1 && ub <= te + 1e-9 * h) best = f(ub - ts);  // the plane it leaves by
        double a = lb;
        for (double j = __builtin_floor((lb - m.t0) / h) + 1;; ++j) {
            const double gj = m.t0 + j * h, bEnd = gj < ub ? gj : ub, mid = 0.5 * (a + bEnd);
            if (mid >= te) break;
            if (mid >= ts) {
                const double x = f(mid - ts);
                best = x > best ? x : best;
            }
            if (!(gj < ub)) break;
            a = bEnd;
        }
        return best;
    }

    // Max: the batch's cells whose corners can beat the bound, their cubics, and the ray's maximum
    // and bound raised by those whose maximum (or whose split-march samples) beat it.
    static void runMax(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, CubicMarch& m) {
        const double inf = __builtin_inf();
        for (int c = 0; c < b.n; c += V::N) {
            const M valid = V::firstLanes(b.n - c);
            Corners a;
            cornersOf(t, b, c, a);
            const D bound = V::set1(double(m.bound));
            const M act = V::andMask(valid, V::gt(a.hi(), bound));
            if (!V::any(act)) continue;
            m.cells += unsigned(V::count(act));
            D k0, k1, k2, k3;
            cubicOf(t, r, b, c, a, k0, k1, k2, k3);
            const D L = V::load(b.L + c);
            const D top = cubicMax(k0, k1, k2, k3, L);
            if (!(m.h > 0)) {
                const double x = V::hmax(V::blend(act, V::set1(-inf), top));
                m.hit = 1;
                raise(t, m, x);
                continue;
            }
            const M pass = V::andMask(act, V::gt(top, bound));
            if (!V::any(pass)) continue;
            alignas(64) double q0[V::N], q1[V::N], q2[V::N], q3[V::N], tops[V::N];
            V::store(q0, k0);
            V::store(q1, k1);
            V::store(q2, k2);
            V::store(q3, k3);
            V::store(tops, V::blend(pass, V::set1(-inf), top));
            for (int j = 0; j < V::N; ++j) {
                if (!(tops[j] > double(m.bound))) continue;  // (the lanes before may have raised it)
                const std::int32_t ci[3] = {b.ix[c + j], b.iy[c + j], b.iz[c + j]};
                const double x = splitSamplesMax(t, r, m, q0[j], q1[j], q2[j], q3[j], b.t[c + j], b.L[c + j], ci);
                if (!(x > -inf)) continue;
                m.hit = 1;
                raise(t, m, x);
            }
        }
    }
    // The ray's maximum raised to x (where x is above it), and the bound with it (CellMaxBytes::below).
    static inline void raise(const CubicBatchTables& t, CubicMarch& m, double x) {
        if (x > m.maxX) m.maxX = x;
        if (float(m.maxX) > m.bound) {
            m.bound = float(m.maxX);
            if (!(m.bound >= t.cellMaxLo)) return;
            const double u = __builtin_floor((double(m.bound) - t.cellMaxLo) / t.cellMaxStep);
            m.need = (u >= 255 ? 255 : std::int32_t(u)) + 1;
        }
    }

    static CubicBatchResult run(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, double tolerance) {
        const D zero = V::set1(0), one = V::set1(1), tol = V::set1(tolerance);
        const D nzLo = V::set1(t.nzLo), nzHi = V::set1(t.nzHi);
        D total = zero;
        CubicBatchResult out{0, 0};
        Queue Q;
        int queued = 0;
        for (int c = 0; c < b.n; c += V::N) {
            const M valid = V::firstLanes(b.n - c);
            Corners a;
            cornersOf(t, b, c, a);
            const D lo = a.lo(), hi = a.hi();
            // The TF is zero outside [nzLo, nzHi]: a cell entirely outside adds nothing.
            const M act = V::andMask(valid, V::andMask(V::ge(hi, nzLo), V::le(lo, nzHi)));
            if (!V::any(act)) continue;
            out.cells += unsigned(V::count(act));
            D k0, k1, k2, k3;
            cubicOf(t, r, b, c, a, k0, k1, k2, k3);
            const D L = V::load(b.L + c);
            // chordDeviation: 0.25 L² (|k2| + 2|k3| L), and the sub-pieces it asks for.
            const D k3L = V::mul(k3, L);
            const D dev = V::mul(V::mul(V::set1(0.25), V::mul(L, L)), V::max(V::abs(V::add(k2, k3L)), V::abs(V::add(k2, V::add(k3L, k3L)))));
            const D want = V::min(V::set1(double(kMaxSubPieces)), V::ceil(V::sqrt(V::div(dev, tol))));
            const D nSub = V::blend(V::andMask(act, V::gt(dev, tol)), one, want);
            const D ds = V::div(L, nSub);
            if constexpr (V::kCompress) {
                // Every cell's ends here, side by side; a cell of one sub-piece is then done, the
                // others are queued for their inner points (cells with nothing to integrate dropped).
                const Point ps = pointAt(t, k0), pe = pointAt(t, cubicAt(k0, k1, k2, k3, L));
                const M single = V::andMask(act, V::eq(nSub, one)), multi = V::andMask(act, V::gt(nSub, one));
                total = V::add(total, subPiece(t, single, ps, pe, L, zero, k2, k3));
                if (!V::any(multi)) continue;
                V::compressStore(Q.k0 + queued, multi, k0);
                V::compressStore(Q.k1 + queued, multi, k1);
                V::compressStore(Q.k2 + queued, multi, k2);
                V::compressStore(Q.k3 + queued, multi, k3);
                V::compressStore(Q.ds + queued, multi, ds);
                V::compressStore(Q.n + queued, multi, nSub);
                V::compressStore(Q.xs + queued, multi, ps.x);
                V::compressStore(Q.Fs + queued, multi, ps.F);
                V::compressStore(Q.qs + queued, multi, ps.q);
                V::compressStore(Q.gs + queued, multi, ps.slope);
                V::compressStore(Q.xe + queued, multi, pe.x);
                V::compressStore(Q.Fe + queued, multi, pe.F);
                V::compressStore(Q.qe + queued, multi, pe.q);
                V::compressStore(Q.ge + queued, multi, pe.slope);
                queued += V::count(multi);
                continue;
            } else {
                total = V::add(total, subPiecesInLockstep(t, act, k0, k1, k2, k3, L, ds, nSub));
            }
        }
        if constexpr (V::kCompress) total = V::add(total, subPiecesRefilled(t, Q, queued));
        out.integral = V::hsum(total);
        return out;
    }

    // The batch's cells integrated into m (with DVR's tolerance for the optical depth in front of
    // them: never looser than the scalar march's), and the batch emptied; true once DVR's optical
    // depth passes tauStop.
    static bool integrate(const CubicBatchTables& t, const CubicRay& r, CubicBatch& b, CubicMarch& m) {
        // (The lanes past n in the last lane group read these: cells of no length.)
        for (int i = b.n; i < (b.n + V::N - 1) / V::N * V::N && i < kCubicBatch; ++i) {
            b.off[i] = b.ix[i] = b.iy[i] = b.iz[i] = 0;
            b.t[i] = b.L[i] = 0;
        }
        if (m.max) {
            runMax(t, r, b, m);
            b.n = 0;
            return false;
        }
        const double tol = m.dvr ? m.tol * (1 + m.acc * (1 + 0.5 * m.acc)) : m.tol;
        const CubicBatchResult got = run(t, r, b, tol);
        b.n = 0;
        m.acc += got.integral;
        m.cells += got.cells;
        return m.dvr && m.acc > m.tauStop;
    }

    // The planes one axis's cells are bounded by, along one run [ta, tb) of the ray: the run starts
    // in cell ic, and crosses the planes at t = tn + k·ts, k = 0 … n − 1 (one more cell along dir
    // each); none where the axis has one voxel or the ray runs parallel to its planes.
    struct Planes {
        double tn, ts, perMm;  // perMm = 1 / ts
        int ic, dir, n;
    };
    // Of the crossings of p, how many come before t — the ray crosses the planes in the order of t, and
    // of the axis where two fall together (x, y, z: as walkVoxelCells does), `earlier` saying whether
    // p's axis comes before the one t crosses — and the next crossing of p after them (tb if none).
    // Every crossing is worked out as fma(k, ts, tn) wherever it is needed, so each comparison here
    // sees the same double as the cells that start there: the cells tile the run exactly.
    static inline void crossedBefore(const Planes& p, bool earlier, D t, double tb, D& count, D& next) {
        const D n = V::set1(double(p.n)), tn = V::set1(p.tn), ts = V::set1(p.ts), zero = V::set1(0), one = V::set1(1);
        const auto before = [&](D x) { return earlier ? V::le(x, t) : V::lt(x, t); };
        // (Rounding puts the estimate at most one off either way.)
        D c = V::min(V::max(V::add(V::floor(V::mul(V::sub(t, tn), V::set1(p.perMm))), one), zero), n);
        const D back = V::max(V::sub(c, one), zero);
        c = V::blend(V::andMask(V::gt(c, zero), V::notMask(before(V::fma(back, ts, tn)))), c, back);
        const D on = V::min(c, V::sub(n, one));
        c = V::blend(V::andMask(V::lt(c, n), before(V::fma(on, ts, tn))), c, V::add(c, one));
        count = c;
        next = V::blend(V::lt(c, n), V::set1(tb), V::fma(V::min(c, V::sub(n, one)), ts, tn));
    }

    // The voxel cells of [ta, tb) into the batch (integrated whenever it cannot take another lane
    // group): the cell the run starts in, then those that start at each axis's crossings, V::N at a
    // time. A cell's indices are the run's first plus one per crossing before its start, its corner
    // base clamped to the voxels as walkVoxelCells's, its length up to the first crossing after its
    // start (or tb).
    static bool cells(const CubicBatchTables& t, const CubicRay& r, double ta, double tb, CubicBatch& b, CubicMarch& m) {
        if (!(tb > ta)) return false;
        Planes pl[3];
        const double tm = ta + 1e-9 * (tb - ta);  // (the cell the run starts in, not the one it ends at)
        for (int d = 0; d < 3; ++d) {
            Planes& p = pl[d];
            const double x = __builtin_floor(r.o[d] + tm * r.dv[d]);
            p.ic = !(x > -1) ? -1 : (x > t.nTop[d] ? t.nTop[d] : int(x));  // (NaN: the margin)
            p.dir = 0;
            p.n = 0;
            p.tn = p.ts = p.perMm = 0;
            const double dv = r.dv[d];
            if (t.nTop[d] == 0 || !(dv > 1e-300 || dv < -1e-300)) continue;
            p.dir = dv > 0 ? 1 : -1;
            p.perMm = dv > 0 ? dv : -dv;
            p.ts = 1.0 / p.perMm;
            p.tn = ((p.dir > 0 ? p.ic + 1 : p.ic) - r.o[d]) / dv;
            // The planes through the voxel centres 0 … n − 1 the run can cross, those before tb.
            const int most = p.dir > 0 ? t.nTop[d] - p.ic : p.ic + 1;
            const double est = (tb - p.tn) / p.ts;
            int k = !(est > 0) ? 0 : (est >= most ? most : int(est));
            while (k > 0 && !(__builtin_fma(k - 1, p.ts, p.tn) < tb)) --k;
            while (k < most && __builtin_fma(k, p.ts, p.tn) < tb) ++k;
            p.n = k;
        }
        const auto offsetOf = [&](const double i[3]) {
            std::int32_t off = 0;
            for (int d = 0; d < 3; ++d) off += std::int32_t(i[d] < 0 ? 0 : (i[d] > t.base[d] ? t.base[d] : i[d])) * t.stride[d];
            return off;
        };
        // The cell the run starts in.
        if (b.n + 1 > kCubicBatch && integrate(t, r, b, m)) return true;
        const double i0[3] = {double(pl[0].ic), double(pl[1].ic), double(pl[2].ic)};
        if (const std::int32_t off0 = offsetOf(i0), need = m.max ? m.need : t.cellMaxNeeded; need == 0 || t.cellMax[off0] >= need) {
            double end = tb;
            for (int d = 0; d < 3; ++d)
                if (pl[d].n > 0 && pl[d].tn < end) end = pl[d].tn;
            const int c = b.n++;
            b.off[c] = off0;
            b.t[c] = ta;
            b.L[c] = end > ta ? end - ta : 0;
            b.ix[c] = pl[0].ic;
            b.iy[c] = pl[1].ic;
            b.iz[c] = pl[2].ic;
        }
        const D iota = V::iota(), vta = V::set1(ta), zero = V::set1(0);
        for (int a = 0; a < 3; ++a) {
            const Planes& pa = pl[a];
            for (int k0 = 0; k0 < pa.n; k0 += V::N) {
                if (b.n + V::N > kCubicBatch && integrate(t, r, b, m)) return true;
                const D k = V::add(V::set1(double(k0)), iota), k1 = V::add(k, V::set1(1));
                const D ts = V::set1(pa.ts), tn = V::set1(pa.tn), na = V::set1(double(pa.n));
                const D start = V::fma(k, ts, tn);
                D end = V::blend(V::lt(k1, na), V::set1(tb), V::fma(V::min(k1, V::sub(na, V::set1(1))), ts, tn));
                D idx[3], off = zero;
                for (int d = 0; d < 3; ++d) {
                    D count = k1;
                    if (d != a) {
                        count = zero;
                        if (pl[d].n > 0) {
                            D next;
                            crossedBefore(pl[d], d < a, start, tb, count, next);
                            end = V::min(end, next);
                        }
                    }
                    idx[d] = V::add(V::set1(double(pl[d].ic)), V::mul(V::set1(double(pl[d].dir)), count));
                    const D corner = V::min(V::max(idx[d], zero), V::set1(double(t.base[d])));
                    off = V::fma(corner, V::set1(double(t.stride[d])), off);
                }
                // Only the cells that can add something, side by side.
                const I offI = V::toIndex(off);
                M keep = V::firstLanes(pa.n - k0);
                if (const std::int32_t need = m.max ? m.need : t.cellMaxNeeded; need > 0) keep = V::andMask(keep, V::bytesAtLeast(t.cellMax, offI, need));
                const D s = V::max(start, vta);
                V::store(b.t + b.n, V::compress(keep, s));
                V::store(b.L + b.n, V::compress(keep, V::max(V::sub(V::min(end, V::set1(tb)), s), zero)));
                V::storeIndex(b.off + b.n, V::compressIndex(keep, offI));
                V::storeIndex(b.ix + b.n, V::compressIndex(keep, V::toIndex(idx[0])));
                V::storeIndex(b.iy + b.n, V::compressIndex(keep, V::toIndex(idx[1])));
                V::storeIndex(b.iz + b.n, V::compressIndex(keep, V::toIndex(idx[2])));
                b.n += V::count(keep);
            }
        }
        return false;
    }
};

}  // namespace hdrvr::cpu::simd
