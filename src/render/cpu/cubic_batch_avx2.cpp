// The batched cubic march's kernel for AVX2 (four doubles a lane group). Built with -mavx2 -mfma
// (this file only) and run only where the CPU reports both (cubic_batch.cpp).
#include "render/cpu/cubic_batch_kernel.h"

#include <immintrin.h>

namespace hdrvr::cpu {

namespace {

struct Avx2 {
    using D = __m256d;
    using I = __m128i;
    using M = __m256d;  // all ones or all zeros per lane
    static constexpr int N = 4;
    static constexpr bool kCompress = false;  // lanes in lockstep (AVX2 has no compress or expand)
    static D set1(double x) { return _mm256_set1_pd(x); }
    static D load(const double* p) { return _mm256_loadu_pd(p); }
    static I loadIndex(const std::int32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
    static I addIndex(I a, std::int32_t k) { return _mm_add_epi32(a, _mm_set1_epi32(k)); }
    static I twice(I a) { return _mm_slli_epi32(a, 1); }
    static I toIndex(D x) { return _mm256_cvttpd_epi32(x); }
    static D toDouble(I i) { return _mm256_cvtepi32_pd(i); }
    static D gatherF(const double* base, I i) { return _mm256_i32gather_pd(base, i, 8); }
    static D gatherQ(const float* base, I i) { return _mm256_cvtps_pd(_mm_i32gather_ps(base, i, 4)); }
    // Four pairs of floats, 8 bytes from base + 4·i each, as their first and second floats.
    static void gatherPairs(const float* base, I i, D& first, D& second) {
        const __m256 x = _mm256_castpd_ps(_mm256_i32gather_pd(reinterpret_cast<const double*>(base), i, 4));
        const __m256 split = _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
        first = _mm256_cvtps_pd(_mm256_castps256_ps128(split));
        second = _mm256_cvtps_pd(_mm256_extractf128_ps(split, 1));
    }
    static D add(D a, D b) { return _mm256_add_pd(a, b); }
    static D sub(D a, D b) { return _mm256_sub_pd(a, b); }
    static D mul(D a, D b) { return _mm256_mul_pd(a, b); }
    static D div(D a, D b) { return _mm256_div_pd(a, b); }
    static D min(D a, D b) { return _mm256_min_pd(a, b); }
    static D max(D a, D b) { return _mm256_max_pd(a, b); }
    static D abs(D a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
    static D sqrt(D a) { return _mm256_sqrt_pd(a); }
    static D ceil(D a) { return _mm256_ceil_pd(a); }
    static M lt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
    static M le(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
    static M gt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
    static M ge(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
    static M eq(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
    static M notGt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NGT_UQ); }  // !(a > b), NaN included
    static M andMask(M a, M b) { return _mm256_and_pd(a, b); }
    static M orMask(M a, M b) { return _mm256_or_pd(a, b); }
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

}  // namespace hdrvr::cpu
