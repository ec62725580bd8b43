// A keyframe-pair tree frozen at one time: every inner node's planes blended to that time and
// every leaf's triangles blended to it, in leaf-slot order.
//
// A pair tree serves any time of its pair because traversal blends each node's planes, and
// each leaf triangle's vertices, to the ray's time as it goes (keyframe_planes.hpp). When all
// of a frame's rays share one time, that blend is the same for every ray that reaches a node:
// done once per frame for the whole tree, it turns the pair tree into what eager traces (plain
// nodes, triangles side by side in leaf order), at the cost of one streaming pass over the
// nodes and triangles. The snapshot holds the very floats the on-the-fly blend computes, so a
// ray hits the same triangle at the same t, u and v through either.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/keyframe_planes.hpp"
#include "bihrt/bih/triangle_leaf.hpp"

namespace bihrt {

class PairTreeSnapshot {
 public:
  /// Blends `nodes` (a pair tree's node source at local time at.t) and `triangles` (its
  /// leaves' triangles at that time) into the snapshot, in parallel.
  void take(const BlendedPlaneNodes& nodes, const BlendedTriangles& triangles,
            const KeyframeTime& at);
  /// Forgets the snapshot (it holds no time until the next take()).
  void clear() { at_ = {kNoPair, 0.0f}; }
  /// Whether the snapshot is of pair at.pair at local time at.t, bit for bit.
  bool holds(const KeyframeTime& at) const { return identical(at_, at); }

  /// The frozen nodes, indexed as the pair tree's (a node source for traversal).
  const BihTree& nodes() const { return tree_; }
  /// The frozen triangles, with the pair tree's ids (a leaf-triangle source for traversal).
  GatheredTriangles triangles(std::span<const std::uint32_t> prim_ids) const {
    return {prim_ids, triangles_};
  }
  std::size_t memory_bytes() const {
    return tree_.nodes.capacity() * sizeof(BihNode) +
           triangles_.capacity() * sizeof(TriangleVertices) + vertices_.capacity() * sizeof(Vec3);
  }

 private:
  static constexpr std::uint32_t kNoPair = std::numeric_limits<std::uint32_t>::max();
  void blend_nodes(const BlendedPlaneNodes& nodes);
  void blend_triangles(const BlendedTriangles& triangles);

  BihTree tree_;  // nodes only: the ids stay with the pair tree
  std::vector<TriangleVertices> triangles_;
  std::vector<Vec3> vertices_;  // every vertex at the time, blended once however many use it
  KeyframeTime at_{kNoPair, 0.0f};
};

}  // namespace bihrt
