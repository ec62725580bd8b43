#include "mesh_builder.hpp"

#include <cmath>

namespace bihrt::builtin {

Mat3 rotation(const Vec3& axis, float angle) {
  // Rodrigues' formula, column by column: R e = e cos + (axis x e) sin + axis (axis . e)(1 - cos).
  const float c = std::cos(angle), s = std::sin(angle);
  const auto rotate = [&](const Vec3& e) {
    return e * c + cross(axis, e) * s + axis * (dot(axis, e) * (1.0f - c));
  };
  return {rotate({1, 0, 0}), rotate({0, 1, 0}), rotate({0, 0, 1})};
}

Mat3 frame_along(const Vec3& axis) {
  const Vec3 reference = std::fabs(axis.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 0, 1};
  const Vec3 z = normalize(cross(reference, axis));
  return {cross(axis, z), axis, z};
}

Mat3 frame_along(const Vec3& axis, const Vec3& hint) {
  const Vec3 x = normalize(hint - axis * dot(hint, axis));
  return {x, axis, cross(x, axis)};
}

float smoothstep(float lo, float hi, float x) {
  const float t = std::clamp((x - lo) / (hi - lo), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

std::uint64_t Rng::next_u64() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

float Rng::uniform() {
  return static_cast<float>(next_u64() >> 40) * 0x1.0p-24f;
}

std::uint32_t Rng::below(std::uint32_t n) {
  // Multiply-shift (Lemire 2019) without the rejection step: the bias of 2^-32 is irrelevant here.
  return static_cast<std::uint32_t>(((next_u64() >> 32) * n) >> 32);
}

std::vector<Ring> ellipsoid_rings(float half_height, float radius, int rings) {
  std::vector<Ring> out;
  for (int i = 1; i <= rings; ++i) {
    const float latitude = kPi * (static_cast<float>(i) / static_cast<float>(rings + 1) - 0.5f);
    out.push_back({half_height * std::sin(latitude), radius * std::cos(latitude)});
  }
  return out;
}

std::vector<Ring> capsule_rings(float length, float r0, float r1, int cap_rings, int body_rings) {
  std::vector<Ring> out;
  const float quarter = 0.5f * kPi / static_cast<float>(cap_rings);
  for (int i = 1; i <= cap_rings; ++i) {
    const float latitude = -0.5f * kPi + quarter * static_cast<float>(i);
    out.push_back({r0 * std::sin(latitude), r0 * std::cos(latitude)});
  }
  for (int i = 1; i <= body_rings; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(body_rings + 1);
    out.push_back({length * u, r0 + (r1 - r0) * u});
  }
  for (int i = 0; i < cap_rings; ++i) {
    const float latitude = quarter * static_cast<float>(i);
    out.push_back({length + r1 * std::sin(latitude), r1 * std::cos(latitude)});
  }
  return out;
}

namespace {

// The superellipse sign(c)|c|^e: e = 1 is the circle, smaller exponents square it off.
float superellipse(float c, float exponent) {
  if (exponent == 1.0f) return c;
  return std::copysign(std::pow(std::fabs(c), exponent), c);
}

}  // namespace

VertexRange MeshBuilder::add_lathe(const Lathe& lathe) {
  const auto segments = static_cast<std::uint32_t>(lathe.segments);
  const auto rings = static_cast<std::uint32_t>(lathe.rings.size());
  const VertexRange range{vertex_count(), rings * segments + 2};
  const auto place = [&](float x, float h, float z) {
    positions_.push_back(lathe.origin + lathe.axes * Vec3{x, h, z});
  };
  place(0.0f, lathe.bottom, 0.0f);
  for (const Ring& ring : lathe.rings)
    for (std::uint32_t j = 0; j < segments; ++j) {
      const float angle = 2.0f * kPi * static_cast<float>(j) / static_cast<float>(segments);
      place(ring.radius * superellipse(std::cos(angle), lathe.squareness), ring.height,
            ring.radius * lathe.depth_scale * superellipse(std::sin(angle), lathe.squareness));
    }
  place(0.0f, lathe.top, 0.0f);

  // Winding: (lower, upper, next lower) turns counter-clockwise seen from outside, so the
  // area-weighted normals Animation computes point out of the surface.
  const std::uint32_t bottom = range.first, top = range.first + range.count - 1;
  const auto at = [&](std::uint32_t r, std::uint32_t j) {
    return range.first + 1 + r * segments + j % segments;
  };
  for (std::uint32_t j = 0; j < segments; ++j) {
    faces_.push_back({bottom, at(0, j), at(0, j + 1)});
    for (std::uint32_t r = 0; r + 1 < rings; ++r) {
      faces_.push_back({at(r, j), at(r + 1, j), at(r, j + 1)});
      faces_.push_back({at(r, j + 1), at(r + 1, j), at(r + 1, j + 1)});
    }
    faces_.push_back({at(rings - 1, j), top, at(rings - 1, j + 1)});
  }
  return range;
}

VertexRange MeshBuilder::append(const MeshBuilder& other) {
  const VertexRange range{vertex_count(), other.vertex_count()};
  positions_.insert(positions_.end(), other.positions_.begin(), other.positions_.end());
  for (const Face& f : other.faces_)
    faces_.push_back({f[0] + range.first, f[1] + range.first, f[2] + range.first});
  return range;
}

VertexRange MeshBuilder::add_ellipsoid(const Vec3& center, const Mat3& axes, const Vec3& radii,
                                       int rings, int segments) {
  Lathe lathe;
  lathe.origin = center;
  lathe.axes = axes;
  lathe.bottom = -radii.y;
  lathe.top = radii.y;
  lathe.rings = ellipsoid_rings(radii.y, radii.x, rings);
  lathe.segments = segments;
  lathe.depth_scale = radii.z / radii.x;
  return add_lathe(lathe);
}

VertexRange MeshBuilder::add_capsule(const Vec3& a, const Vec3& b, float r0, float r1, int segments,
                                     int cap_rings, int body_rings) {
  const float length = bihrt::length(b - a);
  Lathe lathe;
  lathe.origin = a;
  lathe.axes = frame_along((b - a) / length);
  lathe.bottom = -r0;
  lathe.top = length + r1;
  lathe.rings = capsule_rings(length, r0, r1, cap_rings, body_rings);
  lathe.segments = segments;
  return add_lathe(lathe);
}

}  // namespace bihrt::builtin
