#include "bihrt/render/shading.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bihrt {

namespace {

std::uint8_t blend_channel(std::uint8_t top, std::uint8_t bottom, int y, int height) {
  // The blend at the row centre (y + 1/2) / height in integers, rounded half up.
  const long long weight = 2LL * y + 1;
  const long long span = 2LL * height;
  const long long sum = top * (span - weight) + bottom * weight;
  return static_cast<std::uint8_t>((2 * sum + span) / (2 * span));
}

// A 32-bit avalanche mix (the "lowbias32" constants of Chris Wellons' hash prospector).
std::uint32_t mix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

}  // namespace

Rgb8 background_colour(int y, int height) {
  return {blend_channel(kBackgroundTop.r, kBackgroundBottom.r, y, height),
          blend_channel(kBackgroundTop.g, kBackgroundBottom.g, y, height),
          blend_channel(kBackgroundTop.b, kBackgroundBottom.b, y, height)};
}

Vec3 to_linear(Rgb8 colour) {
  const auto channel = [](std::uint8_t c) {
    const float display = static_cast<float>(c) / 255.0f;
    return display * display;
  };
  return {channel(colour.r), channel(colour.g), channel(colour.b)};
}

float hash_to_unit(std::uint32_t pixel, std::uint32_t sample, std::uint32_t dimension) {
  const std::uint32_t h = mix32(mix32(mix32(pixel) ^ sample) + dimension * 0x9e3779b9U);
  // The top 24 bits fill a float's mantissa exactly, so the result is below 1.
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

Vec3 cosine_hemisphere(const Vec3& normal, float u1, float u2) {
  // An orthonormal basis around the normal without branches on its direction
  // (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
  const float sign = std::copysign(1.0f, normal.z);
  const float a = -1.0f / (sign + normal.z);
  const float b = normal.x * normal.y * a;
  const Vec3 tangent{1.0f + sign * normal.x * normal.x * a, sign * b, -sign * normal.x};
  const Vec3 bitangent{b, sign + normal.y * normal.y * a, -normal.y};
  const float radius = std::sqrt(u1);
  const float phi = 2.0f * std::numbers::pi_v<float> * u2;
  const float lift = std::sqrt(std::max(0.0f, 1.0f - u1));
  return tangent * (radius * std::cos(phi)) + bitangent * (radius * std::sin(phi)) + normal * lift;
}

}  // namespace bihrt
