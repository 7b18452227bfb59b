// The batched cubic march's kernel for AVX-512 (eight doubles a lane group). Built with -mavx512f
// (this file only) and run only where the CPU reports AVX-512F (cubic_batch.cpp).
#include "render/cpu/cubic_batch_kernel.h"

#include <immintrin.h>

namespace hdrvr::cpu {

namespace {

struct Avx512 {
    using D = __m512d;
    using I = __m256i;
    using M = __mmask8;
    static constexpr int N = 8;
    static constexpr bool kCompress = true;  // lanes refill from a queue (compress, expand)
    // The lanes of m, side by side, to p[0 … count(m)) (and what follows, to p + 8: scratch).
    static void compressStore(double* p, M m, D x) { _mm512_storeu_pd(p, _mm512_maskz_compress_pd(m, x)); }
    // Lanes of m take p[0], p[1], … in order; the others keep x's.
    static D expand(D x, M m, const double* p) { return _mm512_mask_expand_pd(x, m, _mm512_loadu_pd(p)); }
    // The lanes of m, side by side from the first (the rest: 0).
    static D compress(M m, D x) { return _mm512_maskz_compress_pd(m, x); }
    static I compressIndex(M m, I i) { return _mm512_castsi512_si256(_mm512_maskz_compress_epi32(__mmask16(m), _mm512_castsi256_si512(i))); }
    // The lanes whose byte at base + i is at least k (4 bytes read from each: base needs 3 spare).
    static M bytesAtLeast(const std::uint8_t* base, I i, std::int32_t k) {
        const __m256i b = _mm256_and_si256(_mm256_i32gather_epi32(reinterpret_cast<const int*>(base), i, 1), _mm256_set1_epi32(0xFF));
        return M(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(b, _mm256_set1_epi32(k - 1)))));
    }
    static D set1(double x) { return _mm512_set1_pd(x); }
    static D load(const double* p) { return _mm512_loadu_pd(p); }
    static void store(double* p, D x) { _mm512_storeu_pd(p, x); }
    static void storeIndex(std::int32_t* p, I i) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), i); }
    static D iota() { return _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7); }
    static I loadIndex(const std::int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
    static I addIndex(I a, std::int32_t k) { return _mm256_add_epi32(a, _mm256_set1_epi32(k)); }
    static I toIndex(D x) { return _mm512_cvttpd_epi32(x); }
    static D toDouble(I i) { return _mm512_cvtepi32_pd(i); }
    static D gatherQ(const float* base, I i) { return _mm512_cvtps_pd(_mm256_i32gather_ps(base, i, 4)); }
    // The two reads below by eight scalar loads each: on the AMD cores measured (EPYC) that is
    // faster than the gather instructions (CT head DVR 4 % less CPU time for both).
    // Eight pairs of floats, 8 bytes from base + i[lane] + k each, as their first and second floats.
    static void pairsAt(const float* base, const std::int32_t* i, std::int32_t k, D& first, D& second) {
        const auto pair = [&](int lane) {
            long long v;
            __builtin_memcpy(&v, base + i[lane] + k, 8);
            return v;
        };
        const __m512i x = _mm512_setr_epi64(pair(0), pair(1), pair(2), pair(3), pair(4), pair(5), pair(6), pair(7));
        first = _mm512_cvtps_pd(_mm256_castsi256_ps(_mm512_cvtepi64_epi32(x)));
        second = _mm512_cvtps_pd(_mm256_castsi256_ps(_mm512_cvtepi64_epi32(_mm512_srli_epi64(x, 32))));
    }
    // The table's nodes i: F[i], and q[i], q[i + 1] (from their pairs).
    static void nodesAt(const double* F, const float* qPairs, I i, D& Fi, D& qi, D& qi1) {
        alignas(32) std::int32_t j[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(j), i);
        Fi = _mm512_setr_pd(F[j[0]], F[j[1]], F[j[2]], F[j[3]], F[j[4]], F[j[5]], F[j[6]], F[j[7]]);
        for (int& n : j) n *= 2;
        pairsAt(qPairs, j, 0, qi, qi1);
    }
    static D add(D a, D b) { return _mm512_add_pd(a, b); }
    static D sub(D a, D b) { return _mm512_sub_pd(a, b); }
    static D mul(D a, D b) { return _mm512_mul_pd(a, b); }
    static D fma(D a, D b, D c) { return _mm512_fmadd_pd(a, b, c); }  // a·b + c, rounded once
    static D div(D a, D b) { return _mm512_div_pd(a, b); }
    static D min(D a, D b) { return _mm512_min_pd(a, b); }
    static D max(D a, D b) { return _mm512_max_pd(a, b); }
    static D abs(D a) { return _mm512_abs_pd(a); }
    static D sqrt(D a) { return _mm512_sqrt_pd(a); }
    static D ceil(D a) { return _mm512_roundscale_pd(a, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC); }
    static D floor(D a) { return _mm512_roundscale_pd(a, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC); }
    static M lt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
    static M le(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
    static M gt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
    static M ge(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_GE_OQ); }
    static M eq(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_EQ_OQ); }
    static M notGt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_NGT_UQ); }  // !(a > b), NaN included
    static M andMask(M a, M b) { return M(a & b); }
    static M orMask(M a, M b) { return M(a | b); }
    static M notMask(M a) { return M(~a); }
    static D blend(M m, D a, D b) { return _mm512_mask_blend_pd(m, a, b); }  // b where m, else a
    static bool any(M m) { return m != 0; }
    static int count(M m) { return __builtin_popcount(unsigned(m)); }
    static M firstLanes(int k) { return k >= N ? M(0xFF) : M((1u << k) - 1); }
    static double hsum(D x) { return _mm512_reduce_add_pd(x); }
    static double hmax(D x) { return _mm512_reduce_max_pd(x); }
};

}  // namespace

CubicBatchResult cubicBatchAvx512(const CubicBatchTables& t, const CubicRay& r, const CubicBatch& b, double tol) {
    return simd::CubicBatchKernelOf<Avx512>::run(t, r, b, tol);
}

bool cubicCellsAvx512(const CubicBatchTables& t, const CubicRay& r, double ta, double tb, CubicBatch& b, CubicMarch& m) {
    return simd::CubicBatchKernelOf<Avx512>::cells(t, r, ta, tb, b, m);
}

void cubicFinishAvx512(const CubicBatchTables& t, const CubicRay& r, CubicBatch& b, CubicMarch& m) {
    if (b.n > 0) simd::CubicBatchKernelOf<Avx512>::integrate(t, r, b, m);
}

}  // namespace hdrvr::cpu
