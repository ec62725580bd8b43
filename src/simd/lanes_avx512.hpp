// Lanes16: sixteen float lanes in one AVX-512 register, and the masks that go with them.
//
// Included only between the target pragmas of an AVX-512 translation unit (packet_avx512.cpp):
// nothing here may be compiled for, or called from, a CPU without AVX-512. Each operation is
// the IEEE operation the scalar code performs, lane by lane (no reciprocal estimates, no fused
// multiply-add), so a packet computes the scalar path's bits.
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "transpose_8x8.hpp"

namespace bihrt::simd {

struct Lanes16 {
  static constexpr int kWidth = 16;
  using Float = __m512;
  using Int = __m512i;
  using Mask = __mmask16;
  // GCC 12 warns that the unmasked _mm512_min_ps/_mm512_max_ps read an undefined register:
  // their zero-masked forms under an all-lanes mask are the same instructions without it.
  static constexpr Mask kAll = 0xFFFF;

  static Float broadcast(float x) { return _mm512_set1_ps(x); }
  static Float load(const float* p) { return _mm512_load_ps(p); }
  static void store(float* p, Float x) { _mm512_store_ps(p, x); }
  /// The lanes of `m` loaded from p, the others zero and not read.
  static Float load_masked(const float* p, Mask m) { return _mm512_maskz_load_ps(m, p); }
  static Int broadcast_int(std::uint32_t x) { return _mm512_set1_epi32(int(x)); }
  static Int load_int(const std::uint32_t* p) { return _mm512_load_si512(p); }
  static void store_int(std::uint32_t* p, Int x) { _mm512_store_si512(p, x); }
  static Float load_unaligned(const float* p) { return _mm512_loadu_ps(p); }
  static Int load_int_unaligned(const std::uint32_t* p) { return _mm512_loadu_si512(p); }
  static void store_unaligned(float* p, Float x) { _mm512_storeu_ps(p, x); }
  static void store_int_unaligned(std::uint32_t* p, Int x) { _mm512_storeu_si512(p, x); }
  /// base[index[k]] in each lane k; every index must be in range. (The masked form: GCC 12
  /// warns that the plain one reads an undefined register.)
  static Float gather(const float* base, Int index) {
    return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), kAll, index, base, 4);
  }
  /// The lanes of `m`, in order, moved down to the lowest lanes (the rest zero). A compress
  /// into a register and a full store: Zen 4 runs the compress that stores to memory slowly.
  static Float compress(Mask m, Float x) { return _mm512_maskz_compress_ps(m, x); }
  static Int compress_int(Mask m, Int x) { return _mm512_maskz_compress_epi32(m, x); }

  /// out[j] = (rows[0][j], ..., rows[15][j]) for j < 8: sixteen rows of eight floats,
  /// transposed (as two 8 x 8 blocks in 256-bit halves, joined at the end).
  static void load_transposed(const float* const rows[kWidth], Float out[8]) {
    __m256 low[8], high[8];
    transpose_8x8<Lanes16>(rows, low);
    transpose_8x8<Lanes16>(rows + 8, high);
    for (int j = 0; j < 8; ++j)
      out[j] = _mm512_insertf32x8(_mm512_castps256_ps512(low[j]), high[j], 1);
  }

  static Float add(Float a, Float b) { return _mm512_add_ps(a, b); }
  static Float sub(Float a, Float b) { return _mm512_sub_ps(a, b); }
  static Float mul(Float a, Float b) { return _mm512_mul_ps(a, b); }
  static Float div(Float a, Float b) { return _mm512_div_ps(a, b); }
  /// a < b ? a : b per lane, NaN giving b: the scalar code's `x < y ? x : y`.
  static Float min(Float a, Float b) { return _mm512_maskz_min_ps(kAll, a, b); }
  /// a > b ? a : b per lane, NaN giving b.
  static Float max(Float a, Float b) { return _mm512_maskz_max_ps(kAll, a, b); }
  static Float abs(Float a) { return _mm512_abs_ps(a); }

  // Ordered comparisons: a NaN operand gives false, as in C++.
  static Mask less(Float a, Float b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  static Mask less_equal(Float a, Float b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
  static Mask greater(Float a, Float b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static Mask equal(Float a, Float b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
  /// a != b per lane; true where either is NaN, as in C++.
  static Mask not_equal(Float a, Float b) { return _mm512_cmp_ps_mask(a, b, _CMP_NEQ_UQ); }
  static Mask less_unsigned(Int a, Int b) { return _mm512_cmplt_epu32_mask(a, b); }

  /// m ? a : b per lane.
  static Float select(Mask m, Float a, Float b) { return _mm512_mask_blend_ps(m, b, a); }
  static Int select_int(Mask m, Int a, Int b) { return _mm512_mask_blend_epi32(m, b, a); }

  /// The next float above each lane (std::nextafter(x, +inf)) for finite x.
  static Float next_up(Float x) {
    const Int bits = _mm512_castps_si512(x);
    const Int one = _mm512_set1_epi32(1);
    const Mask positive = _mm512_cmp_ps_mask(x, _mm512_setzero_ps(), _CMP_GT_OQ);
    const Mask negative = _mm512_cmp_ps_mask(x, _mm512_setzero_ps(), _CMP_LT_OQ);
    // Both zeros step to the smallest positive subnormal, whose bits are 1.
    Int next = one;
    next = _mm512_mask_add_epi32(next, positive, bits, one);
    next = _mm512_mask_sub_epi32(next, negative, bits, one);
    return _mm512_castsi512_ps(next);
  }

  static Mask mask_and(Mask a, Mask b) { return Mask(a & b); }
  static Mask mask_or(Mask a, Mask b) { return Mask(a | b); }
  static Mask mask_and_not(Mask a, Mask b) { return Mask(a & ~b); }
  static bool any(Mask m) { return m != 0; }
  static Mask from_bits(std::uint32_t bits) { return Mask(bits); }
  static std::uint32_t bits(Mask m) { return m; }
  /// The sign bit of each lane, as lane bits.
  static std::uint32_t sign_bits(Float x) { return _mm512_movepi32_mask(_mm512_castps_si512(x)); }
};

}  // namespace bihrt::simd
