// Shading: how a primary hit becomes a colour, and the deterministic random numbers of
// ambient occlusion.
//
// The model is deliberately plain: it exists to make renders readable and comparable, not
// realistic. Ambient, a headlight (a light at the eye, so every visible surface facing the
// camera is lit) and a key light above and behind the camera whose visibility a shadow ray
// decides; ambient occlusion, when on, scales the whole. Misses show a vertical gradient so that
// the silhouette is visible.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "bihrt/render/image.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt {

/// The background at row 0 and at the last row; rows between are the linear blend at the
/// row's centre, rounded to nearest.
inline constexpr Rgb8 kBackgroundTop{40, 56, 88};
inline constexpr Rgb8 kBackgroundBottom{168, 184, 208};

/// The background of row y of an image `height` rows tall.
Rgb8 background_colour(int y, int height);

/// What lights a surface point; each term in [0, 1].
struct ShadingTerms {
  float headlight = 0.0f;   ///< cosine between the normal and the direction to the eye
  float key = 0.0f;         ///< cosine between the normal and the direction to the key light
  float visibility = 1.0f;  ///< 1 if the shadow ray reached the key light (or shadows are off)
  float ambient_occlusion = 1.0f;  ///< fraction of occlusion rays that escaped (1: AO off)
};

/// Linear albedo of every surface: a warm light grey.
inline constexpr Vec3 kAlbedo{0.80f, 0.72f, 0.60f};
inline constexpr float kAmbient = 0.10f;
inline constexpr float kHeadlight = 0.50f;
inline constexpr float kKeyLight = 0.40f;

// Inline, as the next two are, so that the renderer's loop over a tile's surfaces computes
// several at once.
/// The linear colour of a surface point lit by `terms`.
inline Vec3 shade(const ShadingTerms& terms) {
  const float light =
      kAmbient + kHeadlight * terms.headlight + kKeyLight * terms.key * terms.visibility;
  return kAlbedo * (light * terms.ambient_occlusion);
}

/// One channel of to_rgb8().
inline std::uint8_t to_channel(float linear) {
  // NaN (a shading bug) is black.
  const float display = std::sqrt(std::isnan(linear) ? 0.0f : std::clamp(linear, 0.0f, 1.0f));
  // std::lround, which is a library call: for a float in [0, 255] the sum in double is exact,
  // so truncating it rounds half away from zero as lround does.
  return static_cast<std::uint8_t>(static_cast<double>(display * 255.0f) + 0.5);
}

/// Linear colour to 8 bits, clamped, with a square-root approximation of display gamma.
inline Rgb8 to_rgb8(const Vec3& linear) {
  return {to_channel(linear.x), to_channel(linear.y), to_channel(linear.z)};
}

/// The linear colour that to_rgb8() turns back into `colour`: for averaging an image's colours
/// (motion blur's samples) where light adds up.
Vec3 to_linear(Rgb8 colour);

namespace detail {

/// A 32-bit avalanche mix (the "lowbias32" constants of Chris Wellons' hash prospector).
inline std::uint32_t mix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

}  // namespace detail

// Inline, as the next three are, so that the renderer's loop over a batch of occlusion rays
// computes several at once (pixel_batches.hpp).
/// A uniform number in [0, 1) that depends only on its three arguments, so that a render is the
/// same on every run and on any number of threads (a hash, not a sequence).
inline float hash_to_unit(std::uint32_t pixel, std::uint32_t sample, std::uint32_t dimension) {
  const std::uint32_t h =
      detail::mix32(detail::mix32(detail::mix32(pixel) ^ sample) + dimension * 0x9e3779b9U);
  // The top 24 bits fill a float's mantissa exactly, so the result is below 1. Through a signed
  // int, which they fit, since that conversion has a vector instruction.
  return static_cast<float>(static_cast<std::int32_t>(h >> 8)) * (1.0f / 16777216.0f);
}

/// The cosine and sine of the angle 2 pi `turns`, for `turns` in [0, 1), within two units in the
/// last place. Plain arithmetic and choices of values rather than a call to the library, so
/// that it vectorises and every instruction set's copy gives the same floats.
inline void cos_sin_of_turns(float turns, float& cosine, float& sine) {
  // The nearest quarter turn q, exact (4 turns has at most 24 significant bits, and so has its
  // difference from q), and the angle past it, within an eighth of a turn either way.
  const float quarters = 4.0f * turns;
  const auto nearest = static_cast<std::int32_t>(quarters + 0.5f);
  const float angle = (quarters - static_cast<float>(nearest)) * (std::numbers::pi_v<float> / 2);
  const float z = angle * angle;
  // Taylor series, which within pi / 4 fall short by less than 2e-9.
  const float s =
      angle *
      (1.0f + z * (-1.0f / 6 + z * (1.0f / 120 + z * (-1.0f / 5040 + z * (1.0f / 362880)))));
  const float c =
      1.0f + z * (-0.5f + z * (1.0f / 24 + z * (-1.0f / 720 + z * (1.0f / 40320 - z / 3628800))));
  // Turned by q quarters: (c, s), (-s, c), (-c, -s), (s, -c).
  const std::int32_t quarter = nearest & 3;
  const float along = (quarter & 1) ? s : c;
  const float across = (quarter & 1) ? c : s;
  cosine = (quarter == 1 || quarter == 2) ? -along : along;
  sine = (quarter & 2) ? -across : across;
}

/// A direction on the hemisphere around unit `normal`, cosine-weighted (Malley's method: a
/// uniform point on the disk lifted to the hemisphere), from two uniform numbers in [0, 1).
inline Vec3 cosine_hemisphere(const Vec3& normal, float u1, float u2) {
  // An orthonormal basis around the normal without branches on its direction
  // (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
  const float sign = std::copysign(1.0f, normal.z);
  const float a = -1.0f / (sign + normal.z);
  const float b = normal.x * normal.y * a;
  const Vec3 tangent{1.0f + sign * normal.x * normal.x * a, sign * b, -sign * normal.x};
  const Vec3 bitangent{b, sign + normal.y * normal.y * a, -normal.y};
  const float radius = std::sqrt(u1);
  float cosine = 0.0f, sine = 0.0f;
  cos_sin_of_turns(u2, cosine, sine);
  const float lift = std::sqrt(std::max(0.0f, 1.0f - u1));
  return tangent * (radius * cosine) + bitangent * (radius * sine) + normal * lift;
}

/// Sample `sample` of pixel `pixel`'s ambient occlusion rays: a cosine-weighted direction
/// around the smooth normal, mirrored above the triangle where it points below it (around the
/// smooth normal, part of the hemisphere lies below the triangle itself, which must not count
/// as its own occluder).
inline Vec3 occlusion_direction(const Vec3& smooth, const Vec3& geometric, std::uint32_t pixel,
                                std::uint32_t sample) {
  const Vec3 direction =
      cosine_hemisphere(smooth, hash_to_unit(pixel, sample, 0), hash_to_unit(pixel, sample, 1));
  const float below = dot(direction, geometric);
  return below < 0.0f ? direction - (2.0f * below) * geometric : direction;
}

}  // namespace bihrt
