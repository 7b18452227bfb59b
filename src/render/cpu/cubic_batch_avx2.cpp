// The batched cubic march's kernel for AVX2 (four doubles a lane group). Built with -mavx2 -mfma
// (this file only) and run only where the CPU reports both (cubic_batch.cpp).
#include "render/cpu/cubic_batch_kernel.h"

#include <immintrin.h>

namespace hdrvr::cpu {

namespace {

// Per 4-bit lane mask, the 32-bit elements that put its lanes first, in order: for lanes of doubles
// (two elements each) and of 32-bit indices.
struct CompressTables {
    __m256i pairs[16], singles[16];
    CompressTables() {
        for (int m = 0; m < 16; ++m) {
            int p[8] = {0, 0, 0, 0, 0, 0, 0, 0}, q[8] = {0, 0, 0, 0, 0, 0, 0, 0}, n = 0;
            for (int lane = 0; lane < 4; ++lane)
                if (m >> lane & 1) {
                    p[2 * n] = 2 * lane;
                    p[2 * n + 1] = 2 * lane + 1;
                    q[n] = lane;
                    ++n;
                }
            pairs[m] = _mm256_setr_epi32(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]);
            singles[m] = _mm256_setr_epi32(q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7]);
        }
    }
};
const CompressTables kCompressTables;
const __m256i* const kCompressPairs = kCompressTables.pairs;
const __m256i* const kCompressSingles = kCompressTables.singles;

struct Avx2 {
    using D = __m256d;
    using I = __m128i;
    using M = __m256d;  // all ones or all zeros per lane
    static constexpr int N = 4;
    static constexpr bool kCompress = false;  // lanes in lockstep (AVX2 has no compress or expand)
    // The lanes of m, side by side from the first (the rest: any), by a permutation per mask.
    static D compress(M m, D x) {
        return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(x), kCompressPairs[_mm256_movemask_pd(m)]));
    }
    static I compressIndex(M m, I i) {
        return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(i), kCompressSingles[_mm256_movemask_pd(m)]));
    }
    // The lanes whose byte at base + i is at least k (4 bytes read from each: base needs 3 spare).
    static M bytesAtLeast(const std::uint8_t* base, I i, std::int32_t k) {
        const __m128i b = _mm_and_si128(_mm_i32gather_epi32(reinterpret_cast<const int*>(base), i, 1), _mm_set1_epi32(0xFF));
        return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_cmpgt_epi32(b, _mm_set1_epi32(k - 1))));
    }
    static D set1(double x) { return _mm256_set1_pd(x); }
    static D load(const double* p) { return _mm256_loadu_pd(p); }
    static void store(double* p, D x) { _mm256_storeu_pd(p, x); }
    static void storeIndex(std::int32_t* p, I i) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), i); }
    static D iota() { return _mm256_setr_pd(0, 1, 2, 3); }
    static I loadIndex(const std::int32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
    static I addIndex(I a, std::int32_t k) { return _mm_add_epi32(a, _mm_set1_epi32(k)); }
    static I toIndex(D x) { return _mm256_cvttpd_epi32(x); }
    static D toDouble(I i) { return _mm256_cvtepi32_pd(i); }
    static D gatherQ(const float* base, I i) { return _mm256_cvtps_pd(_mm_i32gather_ps(base, i, 4)); }
    // (The two reads below by scalar loads: faster than the gather instructions on the AMD cores
    // measured, as in the AVX-512 variant; CT head DVR 9 % less CPU time.)
    // Four pairs of floats, 8 bytes from base + i[lane] + k each.
    static void pairsAt(const float* base, const std::int32_t* i, std::int32_t k, D& first, D& second) {
        const auto pair = [&](int lane) {
            long long v;
            __builtin_memcpy(&v, base + i[lane] + k, 8);
            return v;
        };
        const __m256 x = _mm256_castsi256_ps(_mm256_setr_epi64x(pair(0), pair(1), pair(2), pair(3)));
        const __m256 split = _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
        first = _mm256_cvtps_pd(_mm256_castps256_ps128(split));
        second = _mm256_cvtps_pd(_mm256_extractf128_ps(split, 1));
    }
    // The table's nodes i: F[i], and q[i], q[i + 1] (from their pairs).
    static void nodesAt(const double* F, const float* qPairs, I i, D& Fi, D& qi, D& qi1) {
        alignas(16) std::int32_t j[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(j), i);
        Fi = _mm256_setr_pd(F[j[0]], F[j[1]], F[j[2]], F[j[3]]);
        for (int& n : j) n *= 2;
        pairsAt(qPairs, j, 0, qi, qi1);
    }
    static D add(D a, D b) { return _mm256_add_pd(a, b); }
    static D sub(D a, D b) { return _mm256_sub_pd(a, b); }
    static D mul(D a, D b) { return _mm256_mul_pd(a, b); }
    static D fma(D a, D b, D c) { return _mm256_fmadd_pd(a, b, c); }  // a·b + c, rounded once
    static D div(D a, D b) { return _mm256_div_pd(a, b); }
    static D min(D a, D b) { return _mm256_min_pd(a, b); }
    static D max(D a, D b) { return _mm256_max_pd(a, b); }
    static D abs(D a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
    static D sqrt(D a) { return _mm256_sqrt_pd(a); }
    static D ceil(D a) { return _mm256_ceil_pd(a); }
    static D floor(D a) { return _mm256_floor_pd(a); }
    static M lt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
    static M le(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
    static M gt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
    static M ge(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
    static M eq(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
    static M notGt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NGT_UQ); }  // !(a > b), NaN included
    static M andMask(M a, M b) { return _mm256_and_pd(a, b); }
    static M orMask(M a, M b) { return _mm256_or_pd(a, b); }
    static M notMask(M a) { return _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))); }
    static D blend(M m, D a, D b) { return _mm256_blendv_pd(a, b, m); }  // b where m, else a
    static bool any(M m) { return _mm256_movemask_pd(m) != 0; }
    static int count(M m) { return __builtin_popcount(unsigned(_mm256_movemask_pd(m))); }
    static M firstLanes(int k) { return _mm256_cmp_pd(_mm256_set_pd(3, 2, 1, 0), _mm256_set1_pd(double(k)), _CMP_LT_OQ); }
    static double hsum(D x) {
        const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd(x, 1));
        return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
    }
    static double hmax(D x) {
        const __m128d m = _mm_max_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd(x, 1));
        return _mm_cvtsd_f64(_mm_max_sd(m, _mm_unpackhi_pd(m, m)));
    }
};

}  // namespace

CubicBatchResult cubicBatchAvx2(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, double tol) {
    return simd::CubicBatchKernelOf<Avx2>::run(t, r, b, tol);
}

bool cubicCellsAvx2(const CubicBatchTables& t, const CubicRay& r, double ta, double tb, CubicBatch& b, CubicMarch& m) {
    return simd::CubicBatchKernelOf<Avx2>::cells(t, r, ta, tb, b, m);
}

void cubicFinishAvx2(const CubicBatchTables& t, const CubicRay& r, CubicBatch& b, CubicMarch& m) {
    if (b.n > 0) simd::CubicBatchKernelOf<Avx2>::integrate(t, r, b, m);
}

}  // namespace hdrvr::cpu
