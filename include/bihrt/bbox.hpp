// BBox: an axis-aligned bounding box.
#pragma once

#include <limits>

#include "bihrt/vec3.hpp"

namespace bihrt {

struct BBox {
  Vec3 min{std::numeric_limits<float>::infinity()};
  Vec3 max{-std::numeric_limits<float>::infinity()};

  /// The empty box: extending it by anything gives that thing's box.
  static constexpr BBox empty() { return {}; }
  static constexpr BBox of_point(const Vec3& p) { return {p, p}; }

  constexpr BBox& extend(const Vec3& p) {
    min = bihrt::min(min, p);
    max = bihrt::max(max, p);
    return *this;
  }
  constexpr BBox& extend(const BBox& b) {
    min = bihrt::min(min, b.min);
    max = bihrt::max(max, b.max);
    return *this;
  }

  constexpr bool is_empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
  constexpr Vec3 extent() const { return max - min; }
  constexpr Vec3 center() const { return (min + max) * 0.5f; }
  float diagonal() const { return is_empty() ? 0.0f : length(extent()); }
  /// Half the surface area: what the surface area heuristic compares.
  constexpr float half_area() const {
    if (is_empty()) return 0.0f;
    const Vec3 e = extent();
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
  constexpr bool contains(const Vec3& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z &&
           p.z <= max.z;
  }
  friend constexpr bool operator==(const BBox&, const BBox&) = default;
};

constexpr BBox united(BBox a, const BBox& b) {
  return a.extend(b);
}

}  // namespace bihrt
