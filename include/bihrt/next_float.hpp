// The next float above a float: std::nextafter(x, +infinity), inline.
//
// Nearest-hit tests look "up to and including" the best t so far, to see exact ties, by testing
// below the next float above it. libm's nextafterf is a call that handles every direction; the
// one direction needed here is a few instructions.
#pragma once

#include <bit>
#include <cstdint>
#include <limits>

namespace bihrt {

/// std::nextafter(x, +infinity) for every float x: NaN and +infinity stay, both zeros step to
/// the smallest positive subnormal, -infinity to the lowest finite float.
inline float next_float_up(float x) {
  if (!(x < std::numeric_limits<float>::infinity())) return x;
  if (x == 0.0f) return std::numeric_limits<float>::denorm_min();
  const auto bits = std::bit_cast<std::uint32_t>(x);
  // Away from zero for a positive float, towards it for a negative one.
  return std::bit_cast<float>(x > 0.0f ? bits + 1u : bits - 1u);
}

}  // namespace bihrt
