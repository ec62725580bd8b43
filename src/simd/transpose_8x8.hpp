// An 8 x 8 transpose of floats in 256-bit registers (unpack, shuffle, then swap 128-bit
// halves), the step that turns eight rays stored one after another into eight registers of
// one field each.
//
// Included only between target pragmas of AVX2 or AVX-512. It is a template over the lane
// type that calls it only so that each ISA's copy is a symbol of its own (packet_traversal.hpp
// says why).
#pragma once

#include <immintrin.h>

namespace bihrt::simd {

/// out[j] = (rows[0][j], ..., rows[7][j]) for j < 8.
template <class Lanes>
inline void transpose_8x8(const float* const rows[8], __m256 out[8]) {
  __m256 r[8], t[8];
  for (int k = 0; k < 8; ++k) r[k] = _mm256_loadu_ps(rows[k]);
  for (int k = 0; k < 8; k += 2) {
    t[k] = _mm256_unpacklo_ps(r[k], r[k + 1]);  // (r_k[0], r_k+1[0], r_k[1], r_k+1[1]) per half
    t[k + 1] = _mm256_unpackhi_ps(r[k], r[k + 1]);
  }
  for (int k = 0; k < 8; k += 4) {
    r[k] = _mm256_shuffle_ps(t[k], t[k + 2], _MM_SHUFFLE(1, 0, 1, 0));
    r[k + 1] = _mm256_shuffle_ps(t[k], t[k + 2], _MM_SHUFFLE(3, 2, 3, 2));
    r[k + 2] = _mm256_shuffle_ps(t[k + 1], t[k + 3], _MM_SHUFFLE(1, 0, 1, 0));
    r[k + 3] = _mm256_shuffle_ps(t[k + 1], t[k + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int j = 0; j < 4; ++j) {
    out[j] = _mm256_permute2f128_ps(r[j], r[j + 4], 0x20);
    out[j + 4] = _mm256_permute2f128_ps(r[j], r[j + 4], 0x31);
  }
}

}  // namespace bihrt::simd
