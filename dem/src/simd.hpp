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
#else
#define DEMLA_DEM_SSE2 0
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
