// Keyframe planes: a keyframe-pair tree whose clip planes move with the mesh.
//
// A precomputed tree is built once per keyframe pair over the union of each triangle's boxes in
// both keyframes, so that it is valid at every time of the pair. Its topology must be fixed,
// but its planes need not be: each vertex moves linearly between the keyframes, so the largest
// coordinate of a child's triangles at time t is at most the blend of the largest at each
// keyframe ((1-t) max a + t max b >= max((1-t) a + t b)). Storing every plane at both
// keyframes and blending the two to the ray's time during traversal bounds the triangles as
// they are at that time, not as they sweep over the whole interval: what Embree's motion-blur
// nodes do with bounds at t0 plus a delta. The tree's own planes hold the first keyframe's; a
// parallel array the second's.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_node.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/vertex_bounds.hpp"

namespace bihrt {

/// An inner node's two clip planes at the pair's second keyframe.
struct SecondKeyframePlanes {
  float left = 0.0f, right = 0.0f;
};

/// Refits the planes of `tree` (a tree over the pair's triangles, cuts included) to the
/// triangles' bounds at each end of its interval (the pair's keyframes, or a sub-interval's
/// ends, sub_intervals.hpp): the nodes' own planes to `first`, and `second_planes` (indexed as
/// the nodes, resized) to `second`. Cuts keep their infinite side.
void fit_keyframe_planes(BihTree& tree, std::span<const Face> faces, const VertexBounds& first,
                         const VertexBounds& second,
                         std::vector<SecondKeyframePlanes>& second_planes);

namespace detail {

// The blend of a plane between keyframes, moved outwards by more than the rounding of the
// blend and of any vertex blend it bounds: both are (1-t) x + t y in floats, each off by at
// most (|(1-t) x| + |t y|) ulps of a unit, and a vertex's error beyond the plane's magnitudes
// is covered by its distance below the plane (4 ulps of |x| + |y| cover both, and the addition).
inline float blend_plane(float first, float second, float t, float outwards) {
  if (!std::isfinite(first)) return first;  // a cut's empty side, infinite at both keyframes
  constexpr float kPad = 4.0f * 1.1920929e-7f;
  const float blended = (1.0f - t) * first + t * second;
  return blended + outwards * ((std::fabs(first) + std::fabs(second)) * kPad);
}

}  // namespace detail

/// The node source of a keyframe-pair tree at local time t in [0, 1]: each inner node with its
/// planes blended to t, left plane up and right plane down (conservative).
struct BlendedPlaneNodes {
  const BihTree& tree;
  std::span<const SecondKeyframePlanes> second_planes;
  float t;

  // Always inlined: GCC 12 left it a call in every step of the packet traversal.
  [[gnu::always_inline]] BihNode node(std::uint32_t index) const {
    BihNode node = tree.nodes[index];
    if (node.is_leaf()) return node;
    const SecondKeyframePlanes& second = second_planes[index];
    node.payload[0] =
        std::bit_cast<std::uint32_t>(detail::blend_plane(node.clip_left(), second.left, t, 1.0f));
    node.payload[1] = std::bit_cast<std::uint32_t>(
        detail::blend_plane(node.clip_right(), second.right, t, -1.0f));
    return node;
  }
};

}  // namespace bihrt
