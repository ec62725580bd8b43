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

/// A uniform number in [0, 1) that depends only on its three arguments, so that a render is the
/// same on every run and on any number of threads (a hash, not a sequence).
float hash_to_unit(std::uint32_t pixel, std::uint32_t sample, std::uint32_t dimension);

/// A direction on the hemisphere around unit `normal`, cosine-weighted (Malley's method: a
/// uniform point on the disk lifted to the hemisphere), from two uniform numbers.
Vec3 cosine_hemisphere(const Vec3& normal, float u1, float u2);

}  // namespace bihrt
