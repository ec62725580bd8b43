// Animation: one triangle topology and K >= 1 keyframes of vertex positions.
//
// Global time T is measured in keyframes, T in [0, K-1]. The shape at T is the linear blend of
// keyframes floor(T) and floor(T)+1; the keyframe pair and the local time t in [0, 1] inside it
// are what the precomputed keyframe-pair trees work with.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bihrt/bbox.hpp"
#include "bihrt/result.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt {

/// A triangle as three indices into a keyframe's vertex array.
using Face = std::array<std::uint32_t, 3>;

/// Where a global time falls: keyframe pair (pair, pair + 1) at local time t in [0, 1].
struct KeyframeTime {
  std::uint32_t pair = 0;
  float t = 0.0f;
};

/// Whether two keyframe times are the same pair and the same local time to the bit: what makes
/// one blend of a pair serve both.
inline bool identical(const KeyframeTime& a, const KeyframeTime& b) {
  return a.pair == b.pair && std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t);
}

/// How far vertices travel between successive keyframes, as fractions of the diagonal of the
/// union of all keyframes' bounds.
struct MotionStats {
  double mean_step = 0.0;  ///< mean over vertices and keyframe pairs
  double max_step = 0.0;   ///< largest single vertex step
};

class Animation {
 public:
  /// Validates and takes the data. `normals`, if not empty, holds one normal per vertex for
  /// each keyframe; otherwise area-weighted vertex normals are computed from the mesh.
  /// Errors: no keyframe, no triangle, a vertex count that differs between keyframes, an index
  /// out of range, a coordinate that is not finite.
  static Result<Animation> create(std::vector<Face> faces, std::vector<std::vector<Vec3>> keyframes,
                                  std::vector<std::vector<Vec3>> normals = {});

  std::size_t triangle_count() const { return faces_.size(); }
  std::size_t vertex_count() const { return keyframes_.front().size(); }
  std::size_t keyframe_count() const { return keyframes_.size(); }
  /// Number of keyframe pairs, and so of precomputed trees: K - 1, or 1 for a still mesh.
  std::size_t pair_count() const { return keyframes_.size() > 1 ? keyframes_.size() - 1 : 1; }
  /// The last valid global time, K - 1.
  float duration() const { return static_cast<float>(keyframes_.size() - 1); }

  std::span<const Face> faces() const { return faces_; }
  std::span<const Vec3> keyframe(std::size_t k) const { return keyframes_[k]; }
  std::span<const Vec3> keyframe_normals(std::size_t k) const { return normals_[k]; }
  /// True when the normals came with the input rather than being computed.
  bool has_input_normals() const { return input_normals_; }
  /// True when every vertex belongs to some triangle, so that the box of the vertices is the
  /// box of the mesh.
  bool uses_every_vertex() const { return uses_every_vertex_; }

  /// The pair and local time of global time T, clamped to [0, K-1].
  KeyframeTime locate(float time) const;
  /// The first and second keyframe of pair p (the same keyframe twice for a still mesh).
  std::span<const Vec3> pair_start(std::uint32_t pair) const { return keyframes_[pair]; }
  std::span<const Vec3> pair_end(std::uint32_t pair) const {
    return keyframes_[keyframes_.size() > 1 ? pair + 1 : pair];
  }

  /// Vertex positions at global time T, into `out` (vertex_count() elements). Returns their
  /// box, which costs nothing extra in the same pass.
  BBox blend_positions(float time, std::span<Vec3> out) const;
  /// Vertex normals at global time T, blended and renormalised, into `out`.
  void blend_normals(float time, std::span<Vec3> out) const;
  /// One vertex's normal at `at`, as blend_normals() gives it.
  Vec3 blended_normal(std::uint32_t vertex, KeyframeTime at) const;

  BBox keyframe_bounds(std::size_t k) const;
  BBox union_bounds() const;
  MotionStats motion_stats() const;

 private:
  Animation() = default;

  std::vector<Face> faces_;
  std::vector<std::vector<Vec3>> keyframes_;
  std::vector<std::vector<Vec3>> normals_;
  bool input_normals_ = false;
  bool uses_every_vertex_ = false;
};

/// Area-weighted vertex normals of one keyframe (zero for a vertex of only degenerate faces).
std::vector<Vec3> compute_vertex_normals(std::span<const Face> faces,
                                         std::span<const Vec3> positions);

}  // namespace bihrt
