#pragma once
// The batched cubic march's kernel, written once over a SIMD vocabulary V (lanes of doubles D, of
// 32-bit indices I, lane masks M), and included only by the translation units that define a V for
// their instruction set (cubic_batch_avx2.cpp, cubic_batch_avx512.cpp), each in an anonymous
// namespace: every instantiation then has internal linkage, and no code built for one instruction
// set can be linked into another's place. Nothing from the standard library is used here for the
// same reason. Per lane it does what the scalar march does per cell (march_cubic.h: CellCorners,
// CellCubic::along, chordDeviation, the sub-piece loop, IntegralTable::at and ::mean).
#include "render/cpu/cubic_batch.h"

namespace hdrvr::cpu::simd {

template <class V>
struct CubicBatchKernelOf {
    using D = typename V::D;
    using I = typename V::I;
    using M = typename V::M;

    // IntegralTable::at, with its linear continuation beyond the first and last node.
    static inline D antiderivative(const CubicBatchTables& t, D x) {
        const D u = V::mul(V::sub(x, V::set1(t.x0)), V::set1(t.invDx));
        // (max(u, 0) first: a NaN becomes 0, so the index below stays inside the table.)
        const D uc = V::min(V::max(u, V::set1(0)), V::set1(t.lastNode - 1));
        const I i = V::toIndex(uc);
        const D f = V::sub(u, V::toDouble(i));
        const D Fi = V::gatherF(t.F, i);
        D qi, qi1;
        V::gatherPairs(t.qPairs, V::twice(i), qi, qi1);
        const D inside = V::add(Fi, V::mul(V::set1(t.dx), V::add(V::mul(qi, f), V::mul(V::mul(V::sub(qi1, qi), V::mul(f, f)), V::set1(0.5)))));
        const D below = V::add(V::set1(t.F0), V::mul(V::sub(x, V::set1(t.x0)), V::set1(t.q0)));
        const D above = V::add(V::set1(t.FLast), V::mul(V::sub(x, V::set1(t.xLast)), V::set1(t.qLast)));
        D r = V::blend(V::notGt(u, V::set1(0)), inside, below);
        return V::blend(V::ge(u, V::set1(t.lastNode)), r, above);
    }
    // IntegralTable::mean's point value, for sub-pieces across which the operand barely changes.
    static inline D pointValue(const CubicBatchTables& t, D x) {
        const D u = V::min(V::max(V::mul(V::sub(x, V::set1(t.x0)), V::set1(t.invDx)), V::set1(0)), V::set1(t.lastNode));
        const I i = V::toIndex(V::min(u, V::set1(t.lastNode - 1)));
        const D f = V::sub(u, V::toDouble(i));
        const D qi = V::gatherQ(t.q, i), qi1 = V::gatherQ(t.q, V::addIndex(i, 1));
        return V::add(qi, V::mul(f, V::sub(qi1, qi)));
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

    // One sub-piece's share of the integral, ds times the integrand's mean over [xa, xb] (the
    // point value where the operand barely changes), where `live`.
    static inline D subPiece(const CubicBatchTables& t, M live, D xa, D Fa, D xb, D Fb, D ds) {
        const D d = V::sub(xb, xa);
        D mean = V::div(V::sub(Fb, Fa), d);
        const M flat = V::andMask(live, V::lt(V::abs(d), V::set1(1e-6 * t.dx)));
        if (V::any(flat)) mean = V::blend(flat, mean, pointValue(t, V::mul(V::set1(0.5), V::add(xa, xb))));
        return V::blend(live, V::set1(0), V::mul(mean, ds));
    }
    static inline D cubicAt(D k0, D k1, D k2, D k3, D s) { return V::add(k0, V::mul(s, V::add(k1, V::mul(s, V::add(k2, V::mul(s, k3)))))); }

    // The sub-pieces of one lane group's cells in lockstep: as many rounds as its cell with the most,
    // the others' lanes idle once theirs are done.
    static inline D subPiecesInLockstep(const CubicBatchTables& t, M act, D k0, D k1, D k2, D k3, D L, D ds, D nSub) {
        const int most = int(V::hmax(nSub));
        D sum = V::set1(0), xa = k0, Fa = antiderivative(t, xa);
        for (int i = 1; i <= most; ++i) {
            const D vi = V::set1(double(i));
            const M live = V::andMask(act, V::le(vi, nSub));
            const D xb = cubicAt(k0, k1, k2, k3, V::blend(V::eq(vi, nSub), V::mul(ds, vi), L));
            const D Fb = antiderivative(t, xb);
            sum = V::add(sum, subPiece(t, live, xa, Fa, xb, Fb, ds));
            xa = xb;
            Fa = Fb;
        }
        return sum;
    }

    // The batch's cells with something to integrate, queued (V::kCompress), with a lane group of
    // dead entries (n = 0) after the last.
    struct Queue {
        double k0[kCubicBatch + 8], k1[kCubicBatch + 8], k2[kCubicBatch + 8], k3[kCubicBatch + 8];
        double L[kCubicBatch + 8], ds[kCubicBatch + 8], n[kCubicBatch + 8];
    };
    // The queued cells' sub-pieces with no lane idle but at the end: a lane takes the next cell as
    // soon as its own is done. Each round a lane evaluates one point of its cell (the start, then
    // each sub-piece's end) and integrates the sub-piece it closes.
    static inline D subPiecesRefilled(const CubicBatchTables& t, Queue& Q, int queued) {
        for (int i = queued; i < queued + V::N; ++i) Q.k0[i] = Q.k1[i] = Q.k2[i] = Q.k3[i] = Q.L[i] = Q.ds[i] = Q.n[i] = 0;
        D k0 = V::load(Q.k0), k1 = V::load(Q.k1), k2 = V::load(Q.k2), k3 = V::load(Q.k3);
        D L = V::load(Q.L), ds = V::load(Q.ds), n = V::load(Q.n);
        int next = queued < V::N ? queued : V::N;
        const D zero = V::set1(0), one = V::set1(1);
        M alive = V::gt(n, zero);
        D sum = zero, i = zero, xa = zero, Fa = zero;
        while (V::any(alive)) {
            const D x = cubicAt(k0, k1, k2, k3, V::blend(V::eq(i, n), V::mul(ds, i), L));
            const D F = antiderivative(t, x);
            sum = V::add(sum, subPiece(t, V::andMask(alive, V::gt(i, zero)), xa, Fa, x, F, ds));
            xa = x;
            Fa = F;
            i = V::add(i, one);
            const M done = V::andMask(alive, V::gt(i, n));
            if (!V::any(done)) continue;
            k0 = V::expand(k0, done, Q.k0 + next);
            k1 = V::expand(k1, done, Q.k1 + next);
            k2 = V::expand(k2, done, Q.k2 + next);
            k3 = V::expand(k3, done, Q.k3 + next);
            L = V::expand(L, done, Q.L + next);
            ds = V::expand(ds, done, Q.ds + next);
            n = V::expand(n, done, Q.n + next);
            i = V::blend(done, i, zero);
            next += V::count(done);
            if (next > queued) next = queued;
            alive = V::gt(n, zero);
        }
        return sum;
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
            const I p = V::loadIndex(b.off + c);
            const I pz = V::addIndex(p, t.oz);
            D a0, a1, a2, a3, a4, a5, a6, a7;
            if (t.ox == 1) {  // each corner with its neighbour along x in one 8-byte read
                V::gatherPairs(t.d, p, a0, a1);
                V::gatherPairs(t.d, V::addIndex(p, t.oy), a2, a3);
                V::gatherPairs(t.d, pz, a4, a5);
                V::gatherPairs(t.d, V::addIndex(pz, t.oy), a6, a7);
            } else {
                a0 = V::gatherQ(t.d, p), a1 = V::gatherQ(t.d, V::addIndex(p, t.ox));
                a2 = V::gatherQ(t.d, V::addIndex(p, t.oy)), a3 = V::gatherQ(t.d, V::addIndex(p, t.oy + t.ox));
                a4 = V::gatherQ(t.d, pz), a5 = V::gatherQ(t.d, V::addIndex(pz, t.ox));
                a6 = V::gatherQ(t.d, V::addIndex(pz, t.oy)), a7 = V::gatherQ(t.d, V::addIndex(pz, t.oy + t.ox));
            }
            const D lo = V::min(V::min(V::min(a0, a1), V::min(a2, a3)), V::min(V::min(a4, a5), V::min(a6, a7)));
            const D hi = V::max(V::max(V::max(a0, a1), V::max(a2, a3)), V::max(V::max(a4, a5), V::max(a6, a7)));
            // The TF is zero outside [nzLo, nzHi]: a cell entirely outside adds nothing.
            const M act = V::andMask(valid, V::andMask(V::ge(hi, nzLo), V::le(lo, nzHi)));
            if (!V::any(act)) continue;
            out.cells += unsigned(V::count(act));
            const D A = V::sub(a1, a0), B = V::sub(a2, a0), C = V::sub(a4, a0);
            const D Dd = V::add(V::sub(V::sub(a3, a2), a1), a0), E = V::add(V::sub(V::sub(a5, a4), a1), a0);
            const D F = V::add(V::sub(V::sub(a6, a4), a2), a0);
            const D G = V::sub(V::add(V::add(V::add(V::sub(V::sub(V::sub(a7, a6), a5), a3), a4), a2), a1), a0);
            const D t0 = V::load(b.t + c), L = V::load(b.L + c);
            D u0, v0, w0, su, sv, sw;
            fractions(t, r, 0, t0, V::loadIndex(b.ix + c), u0, su);
            fractions(t, r, 1, t0, V::loadIndex(b.iy + c), v0, sv);
            fractions(t, r, 2, t0, V::loadIndex(b.iz + c), w0, sw);
            const D uv = V::mul(u0, v0), uw = V::mul(u0, w0), vw = V::mul(v0, w0);
            const D k0 = V::add(V::add(V::add(a0, V::mul(A, u0)), V::add(V::mul(B, v0), V::mul(C, w0))),
                                V::add(V::add(V::mul(Dd, uv), V::mul(E, uw)), V::add(V::mul(F, vw), V::mul(G, V::mul(uv, w0)))));
            const D k1 = V::add(V::add(V::add(V::mul(A, su), V::mul(B, sv)), V::add(V::mul(C, sw), V::mul(Dd, V::add(V::mul(u0, sv), V::mul(v0, su))))),
                                V::add(V::add(V::mul(E, V::add(V::mul(u0, sw), V::mul(w0, su))), V::mul(F, V::add(V::mul(v0, sw), V::mul(w0, sv)))),
                                       V::mul(G, V::add(V::add(V::mul(uv, sw), V::mul(uw, sv)), V::mul(vw, su)))));
            const D k2 = V::add(V::add(V::mul(Dd, V::mul(su, sv)), V::mul(E, V::mul(su, sw))),
                                V::add(V::mul(F, V::mul(sv, sw)), V::mul(G, V::add(V::add(V::mul(u0, V::mul(sv, sw)), V::mul(v0, V::mul(su, sw))), V::mul(w0, V::mul(su, sv))))));
            const D k3 = V::mul(G, V::mul(su, V::mul(sv, sw)));
            // chordDeviation: 0.25 L² (|k2| + 2|k3| L), and the sub-pieces it asks for.
            const D dev = V::mul(V::mul(V::set1(0.25), V::mul(L, L)), V::add(V::abs(k2), V::mul(V::set1(2), V::mul(V::abs(k3), L))));
            const D want = V::min(V::set1(double(kMaxSubPieces)), V::ceil(V::sqrt(V::div(dev, tol))));
            const D nSub = V::blend(V::andMask(act, V::gt(dev, tol)), one, want);
            const D ds = V::div(L, nSub);
            if constexpr (V::kCompress) {
                // Queued: the cells with something to integrate, side by side (dead lanes dropped).
                V::compressStore(Q.k0 + queued, act, k0);
                V::compressStore(Q.k1 + queued, act, k1);
                V::compressStore(Q.k2 + queued, act, k2);
                V::compressStore(Q.k3 + queued, act, k3);
                V::compressStore(Q.L + queued, act, L);
                V::compressStore(Q.ds + queued, act, ds);
                V::compressStore(Q.n + queued, act, nSub);
                queued += V::count(act);
                continue;
            } else {
                total = V::add(total, subPiecesInLockstep(t, act, k0, k1, k2, k3, L, ds, nSub));
            }
        }
        if constexpr (V::kCompress) total = subPiecesRefilled(t, Q, queued);
        out.integral = V::hsum(total);
        return out;
    }
};

}  // namespace hdrvr::cpu::simd
