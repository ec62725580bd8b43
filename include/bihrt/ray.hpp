// Ray and Hit: what every intersector takes and returns.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "bihrt/vec3.hpp"

namespace bihrt {

inline constexpr float kInfinity = std::numeric_limits<float>::infinity();
inline constexpr std::uint32_t kNoPrim = 0xFFFFFFFFu;

/// A ray segment origin + s * direction for s in [tmin, tmax]. The direction need not be
/// normalised; t is measured in units of its length.
struct Ray {
  Vec3 origin;
  Vec3 direction;
  float tmin = 0.0f;
  float tmax = kInfinity;
  /// Global animation time (keyframe units) at which the ray sees the mesh. NaN, the default,
  /// means "the time the structure was prepared for". Only structures that serve a range of
  /// times (the precomputed keyframe-pair trees) read it; motion blur sets it per ray.
  float time = std::numeric_limits<float>::quiet_NaN();

  bool has_own_time() const { return !std::isnan(time); }
};

/// The nearest intersection found: ray parameter t, triangle index, and the barycentric
/// coordinates u, v of the triangle's second and third vertex (the first has 1 - u - v).
struct Hit {
  float t = kInfinity;
  std::uint32_t prim = kNoPrim;
  float u = 0.0f;
  float v = 0.0f;

  bool found() const { return prim != kNoPrim; }
};

}  // namespace bihrt
