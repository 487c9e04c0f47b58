#pragma once
// Two-lane double vectors over SSE2 (part of baseline x86-64, so no -march flag is needed),
// for the force pass's pairs of contacts. Each operation is the IEEE operation of the scalar
// code lane by lane, so a lane gives the same bits as the scalar expression written the same
// way; the helpers that mirror std::max / std::min keep their exact semantics (operand order
// matters for NaN and signed zeros). DEMLA_DEM_SSE2 is 0 elsewhere: the scalar code is used.
#if defined(__SSE2__) && !defined(DEMLA_DEM_NO_SIMD)
#define DEMLA_DEM_SSE2 1
#include <emmintrin.h>

#include <cstdint>

namespace demla::dem::detail::simd {

struct V2 {
  __m128d v;
  V2() = default;
  explicit V2(__m128d a) : v(a) {}
  explicit V2(double a) : v(_mm_set1_pd(a)) {}
  void store(double* p) const { _mm_storeu_pd(p, v); }
};

inline V2 operator+(V2 a, V2 b) { return V2(_mm_add_pd(a.v, b.v)); }
inline V2 operator-(V2 a, V2 b) { return V2(_mm_sub_pd(a.v, b.v)); }
inline V2 operator*(V2 a, V2 b) { return V2(_mm_mul_pd(a.v, b.v)); }
inline V2 operator/(V2 a, V2 b) { return V2(_mm_div_pd(a.v, b.v)); }
inline V2 operator-(V2 a) { return V2(_mm_xor_pd(a.v, _mm_set1_pd(-0.0))); }  // sign flip, as -x
inline V2 sqrt(V2 a) { return V2(_mm_sqrt_pd(a.v)); }                       // correctly rounded
inline V2 abs(V2 a) { return V2(_mm_andnot_pd(_mm_set1_pd(-0.0), a.v)); }   // as std::abs
// std::max(a, b) = a < b ? b : a; maxpd(x, y) = x > y ? x : y, so maxpd(b, a).
inline V2 std_max(V2 a, V2 b) { return V2(_mm_max_pd(b.v, a.v)); }
// std::min(a, b) = b < a ? b : a; minpd(x, y) = x < y ? x : y, so minpd(b, a).
inline V2 std_min(V2 a, V2 b) { return V2(_mm_min_pd(b.v, a.v)); }

// Lane by lane mask ? a : b (mask all ones or all zeros per lane: the bits of a or of b).
inline V2 select(__m128d mask, V2 a, V2 b) { return V2(_mm_or_pd(_mm_and_pd(mask, a.v), _mm_andnot_pd(mask, b.v))); }

// {p[k0], p[k1]} (an indexed pair) and {p[k], p[k + 1]} (a contiguous pair).
inline V2 lanes(const double* p, std::uint32_t k0, std::uint32_t k1) { return V2(_mm_loadh_pd(_mm_load_sd(p + k0), p + k1)); }
inline V2 load2(const double* p) { return V2(_mm_loadu_pd(p)); }
inline void store2(double* p, V2 a) { _mm_storeu_pd(p, a.v); }

}  // namespace demla::dem::detail::simd

// Four-lane double vectors over AVX2, for the force pass's quads of contacts where the CPU has
// AVX2 (checked at run time: the library itself is built for baseline x86-64). Every function
// that touches a V4 carries DEMLA_AVX2 (GCC's target attribute), so AVX code is only compiled
// there; a lane performs the IEEE operation of the scalar code, as V2's, so the four-lane,
// two-lane and scalar forms give the same bits (no fused multiply-add: -ffp-contract=off, and
// the target is avx2 without fma).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(DEMLA_DEM_NO_AVX2)
#define DEMLA_DEM_AVX2 1
#include <immintrin.h>
#define DEMLA_AVX2 __attribute__((target("avx2")))

namespace demla::dem::detail::simd {

struct V4 {
  __m256d v;
};

DEMLA_AVX2 inline V4 set4(double a) { return V4{_mm256_set1_pd(a)}; }
DEMLA_AVX2 inline V4 operator+(V4 a, V4 b) { return V4{_mm256_add_pd(a.v, b.v)}; }
DEMLA_AVX2 inline V4 operator-(V4 a, V4 b) { return V4{_mm256_sub_pd(a.v, b.v)}; }
DEMLA_AVX2 inline V4 operator*(V4 a, V4 b) { return V4{_mm256_mul_pd(a.v, b.v)}; }
DEMLA_AVX2 inline V4 operator/(V4 a, V4 b) { return V4{_mm256_div_pd(a.v, b.v)}; }
DEMLA_AVX2 inline V4 operator-(V4 a) { return V4{_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))}; }
DEMLA_AVX2 inline V4 sqrt(V4 a) { return V4{_mm256_sqrt_pd(a.v)}; }
DEMLA_AVX2 inline V4 abs(V4 a) { return V4{_mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v)}; }
// std::max / std::min, operands swapped as V2's (vmaxpd(x, y) = x > y ? x : y).
DEMLA_AVX2 inline V4 std_max(V4 a, V4 b) { return V4{_mm256_max_pd(b.v, a.v)}; }
DEMLA_AVX2 inline V4 std_min(V4 a, V4 b) { return V4{_mm256_min_pd(b.v, a.v)}; }
// Lane by lane mask ? a : b (mask all ones or all zeros per lane).
DEMLA_AVX2 inline V4 select(__m256d mask, V4 a, V4 b) {
  return V4{_mm256_or_pd(_mm256_and_pd(mask, a.v), _mm256_andnot_pd(mask, b.v))};
}
// {p[k[0]], ..., p[k[3]]} (the indices of four consecutive contacts) and {p[k], ..., p[k + 3]}.
// (Four loads and inserts: the hardware gather was slower on the project's machine.)
DEMLA_AVX2 inline V4 gather4(const double* p, const std::uint32_t* k) {
  const __m128d lo = _mm_loadh_pd(_mm_load_sd(p + k[0]), p + k[1]);
  const __m128d hi = _mm_loadh_pd(_mm_load_sd(p + k[2]), p + k[3]);
  return V4{_mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1)};
}
DEMLA_AVX2 inline V4 load4(const double* p) { return V4{_mm256_loadu_pd(p)}; }
DEMLA_AVX2 inline void store4(double* p, V4 a) { _mm256_storeu_pd(p, a.v); }

// Whether the force pass runs its four-lane form: the CPU has AVX2 and it was not turned off,
// by set_avx2(false) or DEMLA_SIMD=sse2 in the environment (read once). The results are the
// same bits either way; the switch is for tests and benches that compare the two.
bool avx2_on();
void set_avx2(bool on);  // true takes effect only where the CPU has AVX2

}  // namespace demla::dem::detail::simd
#else
#define DEMLA_DEM_AVX2 0
#endif
#else
#define DEMLA_DEM_SSE2 0
#define DEMLA_DEM_AVX2 0
#endif

#include <cstdint>

namespace demla::dem::detail {

// Calls f(k) for every k in [begin, end) with a[k] >= bound, in increasing k. Meant for a
// rare match in a long array (the cross contacts of a block): four entries per compare.
template <class F>
inline void for_each_at_least(const std::uint32_t* a, std::uint32_t begin, std::uint32_t end, std::uint32_t bound,
                              F&& f) {
  std::uint32_t k = begin;
#if DEMLA_DEM_SSE2
  if (bound > 0) {
    // Unsigned a >= bound as signed (a ^ 2^31) > ((bound - 1) ^ 2^31).
    const __m128i flip = _mm_set1_epi32(static_cast<int>(0x80000000u));
    const __m128i lim = _mm_set1_epi32(static_cast<int>((bound - 1) ^ 0x80000000u));
    for (; k + 4 <= end; k += 4) {
      const __m128i v = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k)), flip);
      const int m = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(v, lim)));
      if (m != 0) {
        for (int l = 0; l < 4; ++l) {
          if (m & (1 << l)) f(k + static_cast<std::uint32_t>(l));
        }
      }
    }
  }
#endif
  for (; k < end; ++k) {
    if (a[k] >= bound) f(k);
  }
}

}  // namespace demla::dem::detail
