// Vec3: the three-float vector used for positions, directions and normals.
#pragma once

#include <algorithm>
#include <cmath>

namespace bihrt {

struct Vec3 {
  float x = 0, y = 0, z = 0;

  constexpr Vec3() = default;
  constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3(float s) : x(s), y(s), z(s) {}

  constexpr float operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  /// The component of a compile-time axis: a plain load in hot loops, where the comparisons of
  /// operator[] would cost more than the work.
  template <int kAxis>
  constexpr float get() const {
    static_assert(kAxis >= 0 && kAxis < 3);
    if constexpr (kAxis == 0) return x;
    if constexpr (kAxis == 1) return y;
    return z;
  }
  constexpr float& operator[](int axis) { return axis == 0 ? x : (axis == 1 ? y : z); }

  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3& operator+=(const Vec3& o) { return *this = *this + o; }
  constexpr Vec3& operator-=(const Vec3& o) { return *this = *this - o; }
  constexpr Vec3& operator*=(float s) { return *this = *this * s; }

  friend constexpr Vec3 operator+(const Vec3& a, const Vec3& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
  }
  friend constexpr Vec3 operator-(const Vec3& a, const Vec3& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
  }
  friend constexpr Vec3 operator*(const Vec3& a, const Vec3& b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
  }
  friend constexpr Vec3 operator*(const Vec3& a, float s) { return {a.x * s, a.y * s, a.z * s}; }
  friend constexpr Vec3 operator*(float s, const Vec3& a) { return a * s; }
  friend constexpr Vec3 operator/(const Vec3& a, float s) { return a * (1.0f / s); }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr float dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3& a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalize(const Vec3& a) {
  const float len = length(a);
  // a / len is a * (1 / len), and a * 1 is a: a choice of one float, which a loop of
  // normalisations vectorises as a blend.
  const float inverse = 1.0f / len;
  return a * (len > 0 ? inverse : 1.0f);
}
constexpr Vec3 min(const Vec3& a, const Vec3& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
constexpr Vec3 max(const Vec3& a, const Vec3& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
constexpr int largest_axis(const Vec3& a) {
  return a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
}
inline bool is_finite(const Vec3& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

/// The blend of two keyframe positions at local time t in [0, 1].
/// Written as (1-t)a + tb rather than a + t(b-a) so that t = 0 and t = 1 give a and b exactly,
/// and a coordinate that is the same in both keyframes is kept as it is ((1-t)a + ta may be an
/// ulp off a): a still vertex stays exactly still, so a tree built once over the still
/// triangles (still_parts.hpp) tests the very triangles the blended mesh holds. Every strategy
/// blends through this one function, so their blended triangles agree bit for bit.
constexpr float lerp(float a, float b, float t) {
  return a == b ? a : (1.0f - t) * a + t * b;
}
constexpr Vec3 lerp(const Vec3& a, const Vec3& b, float t) {
  return {lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
}

}  // namespace bihrt
