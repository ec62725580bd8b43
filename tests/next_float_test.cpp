// next_float_up() against std::nextafter(x, +infinity), on every kind of float.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "bihrt/next_float.hpp"

namespace bihrt {
namespace {

void expect_as_nextafter(float x) {
  const float want = std::nextafter(x, std::numeric_limits<float>::infinity());
  const float got = next_float_up(x);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(got), std::bit_cast<std::uint32_t>(want))
      << "x = " << x << " (0x" << std::hex << std::bit_cast<std::uint32_t>(x) << ")";
}

TEST(NextFloatUp, EqualsNextafterOnSpecialFloats) {
  using limits = std::numeric_limits<float>;
  for (const float x :
       {0.0f, -0.0f, limits::denorm_min(), -limits::denorm_min(), limits::min(), -limits::min(),
        1.0f, -1.0f, limits::max(), -limits::max(), limits::infinity(), -limits::infinity(),
        std::nextafter(-0.0f, -1.0f), 0.5f, -0.5f})
    expect_as_nextafter(x);
  EXPECT_TRUE(std::isnan(next_float_up(limits::quiet_NaN())));
}

TEST(NextFloatUp, EqualsNextafterOnRandomBitPatterns) {
  std::mt19937 random(17);
  for (int i = 0; i < 100000; ++i) {
    const float x = std::bit_cast<float>(static_cast<std::uint32_t>(random()));
    if (!std::isnan(x)) expect_as_nextafter(x);
  }
}

}  // namespace
}  // namespace bihrt
