// Mesh-building helpers shared by the built-in animation generators: a rotation matrix, a
// deterministic random number generator, and the tessellation of closed surfaces of revolution
// (spheres, ellipsoids, capsules, tapered limbs, trunks, cones) and of height-field terrain.
//
// Every closed surface is one "lathe": a pole, rings of `segments` shared vertices, a pole. With
// n rings it has n * segments + 2 vertices and exactly 2 * n * segments triangles, so a
// generator can hit a triangle budget by choosing ring and segment counts on paper.
// Private to src/builtin; the names live in bihrt::builtin so they cannot clash with the
// library's own types.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt::builtin {

inline constexpr float kPi = 3.14159265358979323846f;

/// A 3x3 matrix stored as its columns: the images of the x, y and z axes.
struct Mat3 {
  Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};

  static constexpr Mat3 identity() { return {}; }
  constexpr Vec3 operator*(const Vec3& v) const { return x * v.x + y * v.y + z * v.z; }
  friend constexpr Mat3 operator*(const Mat3& a, const Mat3& b) {
    return {a * b.x, a * b.y, a * b.z};
  }
  constexpr Mat3 transposed() const { return {{x.x, y.x, z.x}, {x.y, y.y, z.y}, {x.z, y.z, z.z}}; }
};

/// Rotation by `angle` radians about the unit vector `axis` (right-handed).
Mat3 rotation(const Vec3& axis, float angle);
inline Mat3 rotation_x(float angle) {
  return rotation({1, 0, 0}, angle);
}
inline Mat3 rotation_y(float angle) {
  return rotation({0, 1, 0}, angle);
}
inline Mat3 rotation_z(float angle) {
  return rotation({0, 0, 1}, angle);
}
/// An orthonormal frame whose y column is the unit vector `axis`; x and z are arbitrary but
/// a deterministic function of `axis`.
Mat3 frame_along(const Vec3& axis);
/// The same, with the x column the part of `hint` perpendicular to `axis`, for flat shapes
/// whose orientation about the axis matters (a wing, a leaf).
Mat3 frame_along(const Vec3& axis, const Vec3& hint);

/// Hermite smoothstep of x from 0 at `lo` to 1 at `hi`, clamped.
float smoothstep(float lo, float hi, float x);

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny integer generator whose output is the same on
/// every platform, unlike the std distributions, whose algorithms are implementation-defined.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next_u64();
  /// Uniform in [0, 1), from the top 24 bits so that every value is exact in a float.
  float uniform();
  float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0.
  std::uint32_t below(std::uint32_t n);

 private:
  std::uint64_t state_;
};

/// One ring of a lathe: its height along the lathe's axis and its radius there.
struct Ring {
  float height;
  float radius;
};

/// A closed surface of revolution around the y column of `axes`, starting at `origin`.
struct Lathe {
  Vec3 origin{0.0f};
  Mat3 axes;
  float bottom = 0.0f;       ///< height of the first pole
  float top = 1.0f;          ///< height of the last pole
  std::vector<Ring> rings;   ///< between the poles, in order of height
  int segments = 16;         ///< vertices per ring
  float depth_scale = 1.0f;  ///< cross-section radius along the z column relative to x
  float squareness = 1.0f;   ///< cross-section superellipse exponent: 1 round, < 1 boxier
};

/// Rings of an ellipsoid of semi-axis `half_height` along the axis and `radius` across, with
/// poles at -half_height and +half_height; ring heights follow the latitude so the rings are
/// evenly spaced in angle.
std::vector<Ring> ellipsoid_rings(float half_height, float radius, int rings);
/// Rings of a capsule from height 0 to `length` (caps included), whose radius goes linearly
/// from r0 to r1; `cap_rings` rings per hemispherical cap, `body_rings` in between. The poles
/// are at -r0 and length + r1.
std::vector<Ring> capsule_rings(float length, float r0, float r1, int cap_rings, int body_rings);

/// A half-open range of vertex indices: one part of a mesh, for attaching it to a bone.
struct VertexRange {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
};

/// Positions and triangles, appended part by part; every part shares its vertices.
class MeshBuilder {
 public:
  VertexRange add_lathe(const Lathe& lathe);
  /// An ellipsoid centred at `center` with semi-axes radii.x/y/z along the columns of `axes`.
  VertexRange add_ellipsoid(const Vec3& center, const Mat3& axes, const Vec3& radii, int rings,
                            int segments);
  /// A capsule from a to b, radius r0 at a and r1 at b, caps included.
  VertexRange add_capsule(const Vec3& a, const Vec3& b, float r0, float r1, int segments,
                          int cap_rings, int body_rings);
  /// A height field over [x0, x1] x [z0, z1] with nx * nz cells (2 triangles each), facing up.
  template <class HeightFn>
  VertexRange add_terrain(float x0, float x1, float z0, float z1, int nx, int nz,
                          HeightFn&& height);

  /// Appends another mesh's vertices and triangles; returns the range its vertices now hold.
  VertexRange append(const MeshBuilder& other);

  std::vector<Vec3>& positions() { return positions_; }
  const std::vector<Vec3>& positions() const { return positions_; }
  const std::vector<Face>& faces() const { return faces_; }
  std::vector<Face> take_faces() { return std::move(faces_); }
  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(positions_.size()); }

 private:
  std::vector<Vec3> positions_;
  std::vector<Face> faces_;
};

template <class HeightFn>
VertexRange MeshBuilder::add_terrain(float x0, float x1, float z0, float z1, int nx, int nz,
                                     HeightFn&& height) {
  const VertexRange range{vertex_count(), static_cast<std::uint32_t>((nx + 1) * (nz + 1))};
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i <= nx; ++i) {
      const float x = x0 + (x1 - x0) * static_cast<float>(i) / static_cast<float>(nx);
      const float z = z0 + (z1 - z0) * static_cast<float>(j) / static_cast<float>(nz);
      positions_.push_back({x, height(x, z), z});
    }
  const auto at = [&](int i, int j) {
    return range.first + static_cast<std::uint32_t>(j * (nx + 1) + i);
  };
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      // Counter-clockwise seen from above (+y), so the computed normals point up.
      faces_.push_back({at(i, j), at(i, j + 1), at(i + 1, j)});
      faces_.push_back({at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
    }
  return range;
}

}  // namespace bihrt::builtin
