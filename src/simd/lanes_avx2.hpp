// Lanes8: eight float lanes in one AVX2 register, and the masks that go with them (a mask is a
// register whose lanes are all ones or all zeros, as AVX2 compares produce them).
//
// Included only between the target pragmas of an AVX2 translation unit (packet_avx2.cpp):
// nothing here may be compiled for, or called from, a CPU without AVX2. Each operation is the
// IEEE operation the scalar code performs, lane by lane (no reciprocal estimates, no fused
// multiply-add), so a packet computes the scalar path's bits.
#pragma once

#include <immintrin.h>

#include <array>
#include <cstdint>

#include "transpose_8x8.hpp"

namespace bihrt::simd {

/// For each 8-bit lane mask, the indices of its set lanes in order, one per byte: the
/// permutation that compresses them (AVX2 has no compress instruction).
inline constexpr std::array<std::uint64_t, 256> kCompressPermutations8 = [] {
  std::array<std::uint64_t, 256> table{};
  for (unsigned mask = 0; mask < 256; ++mask) {
    unsigned next = 0;
    for (unsigned lane = 0; lane < 8; ++lane)
      if ((mask >> lane) & 1u) table[mask] |= std::uint64_t(lane) << (8 * next++);
  }
  return table;
}();

struct Lanes8 {
  static constexpr int kWidth = 8;
  using Float = __m256;
  using Int = __m256i;
  using Mask = __m256;

  static Float broadcast(float x) { return _mm256_set1_ps(x); }
  static Float load(const float* p) { return _mm256_load_ps(p); }
  static void store(float* p, Float x) { _mm256_store_ps(p, x); }
  /// The lanes of `m` loaded from p, the others zero and not read.
  static Float load_masked(const float* p, Mask m) {
    return _mm256_maskload_ps(p, _mm256_castps_si256(m));
  }
  static Int broadcast_int(std::uint32_t x) { return _mm256_set1_epi32(int(x)); }
  static Int load_int(const std::uint32_t* p) {
    return _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
  }
  static void store_int(std::uint32_t* p, Int x) {
    _mm256_store_si256(reinterpret_cast<__m256i*>(p), x);
  }
  static Float load_unaligned(const float* p) { return _mm256_loadu_ps(p); }
  static Int load_int_unaligned(const std::uint32_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  static void store_unaligned(float* p, Float x) { _mm256_storeu_ps(p, x); }
  static void store_int_unaligned(std::uint32_t* p, Int x) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), x);
  }
  /// base[index[k]] in each lane k; every index must be in range.
  static Float gather(const float* base, Int index) { return _mm256_i32gather_ps(base, index, 4); }
  /// The lanes of `m`, in order, moved down to the lowest lanes (the rest unspecified).
  static Float compress(Mask m, Float x) { return _mm256_permutevar8x32_ps(x, permutation(m)); }
  static Int compress_int(Mask m, Int x) { return _mm256_permutevar8x32_epi32(x, permutation(m)); }

  /// out[j] = (rows[0][j], ..., rows[7][j]) for j < 8: eight rows of eight floats, transposed.
  static void load_transposed(const float* const rows[kWidth], Float out[8]) {
    transpose_8x8<Lanes8>(rows, out);
  }

  static Float add(Float a, Float b) { return _mm256_add_ps(a, b); }
  static Float sub(Float a, Float b) { return _mm256_sub_ps(a, b); }
  static Float mul(Float a, Float b) { return _mm256_mul_ps(a, b); }
  static Float div(Float a, Float b) { return _mm256_div_ps(a, b); }
  /// a < b ? a : b per lane, NaN giving b: the scalar code's `x < y ? x : y`.
  static Float min(Float a, Float b) { return _mm256_min_ps(a, b); }
  /// a > b ? a : b per lane, NaN giving b.
  static Float max(Float a, Float b) { return _mm256_max_ps(a, b); }
  static Float abs(Float a) {
    return _mm256_and_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF)));
  }

  // Ordered comparisons: a NaN operand gives false, as in C++.
  static Mask less(Float a, Float b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  static Mask less_equal(Float a, Float b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
  static Mask greater(Float a, Float b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static Mask equal(Float a, Float b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
  /// a != b per lane; true where either is NaN, as in C++.
  static Mask not_equal(Float a, Float b) { return _mm256_cmp_ps(a, b, _CMP_NEQ_UQ); }
  static Mask less_unsigned(Int a, Int b) {
    // AVX2 compares signed integers only: flipping the sign bits orders unsigned ones.
    const Int flip = _mm256_set1_epi32(int(0x80000000u));
    return _mm256_castsi256_ps(
        _mm256_cmpgt_epi32(_mm256_xor_si256(b, flip), _mm256_xor_si256(a, flip)));
  }

  /// m ? a : b per lane.
  static Float select(Mask m, Float a, Float b) { return _mm256_blendv_ps(b, a, m); }
  static Int select_int(Mask m, Int a, Int b) {
    return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(b), _mm256_castsi256_ps(a), m));
  }

  /// The next float above each lane (std::nextafter(x, +inf)) for finite x.
  static Float next_up(Float x) {
    const Int bits = _mm256_castps_si256(x);
    const Int one = _mm256_set1_epi32(1);
    const Mask positive = _mm256_cmp_ps(x, _mm256_setzero_ps(), _CMP_GT_OQ);
    const Mask negative = _mm256_cmp_ps(x, _mm256_setzero_ps(), _CMP_LT_OQ);
    // Both zeros step to the smallest positive subnormal, whose bits are 1.
    Int next = one;
    next = select_int(positive, _mm256_add_epi32(bits, one), next);
    next = select_int(negative, _mm256_sub_epi32(bits, one), next);
    return _mm256_castsi256_ps(next);
  }

  static Mask mask_and(Mask a, Mask b) { return _mm256_and_ps(a, b); }
  static Mask mask_or(Mask a, Mask b) { return _mm256_or_ps(a, b); }
  static Mask mask_and_not(Mask a, Mask b) { return _mm256_andnot_ps(b, a); }
  static bool any(Mask m) { return _mm256_movemask_ps(m) != 0; }
  static Mask from_bits(std::uint32_t bits) {
    const Int lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    const Int set = _mm256_and_si256(_mm256_set1_epi32(int(bits)), lane_bit);
    return _mm256_castsi256_ps(_mm256_cmpeq_epi32(set, lane_bit));
  }
  static std::uint32_t bits(Mask m) { return std::uint32_t(_mm256_movemask_ps(m)); }
  /// The sign bit of each lane, as lane bits.
  static std::uint32_t sign_bits(Float x) { return std::uint32_t(_mm256_movemask_ps(x)); }

 private:
  static Int permutation(Mask m) {
    const auto packed = std::int64_t(kCompressPermutations8[bits(m)]);
    return _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(packed));
  }
};

}  // namespace bihrt::simd
