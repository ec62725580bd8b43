#include "bihrt/render/shading.hpp"

#include <algorithm>
#include <cmath>

namespace bihrt {

namespace {

std::uint8_t blend_channel(std::uint8_t top, std::uint8_t bottom, int y, int height) {
  // The blend at the row centre (y + 1/2) / height in integers, rounded half up.
  const long long weight = 2LL * y + 1;
  const long long span = 2LL * height;
  const long long sum = top * (span - weight) + bottom * weight;
  return static_cast<std::uint8_t>((2 * sum + span) / (2 * span));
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

}  // namespace bihrt
