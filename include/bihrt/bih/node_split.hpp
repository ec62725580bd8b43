// One step of BIH construction: deciding what a node over a range of PrimRefs becomes, and
// partitioning the range in place. The eager builder applies it recursively up front; the lazy
// tree applies it to one node when the first ray reaches that node. Both share this code, so
// eager and lazy trees are the same tree.
#pragma once

#include <cstdint>
#include <span>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/prim_ref.hpp"

namespace bihrt {

/// A node waiting to be built: its range of refs, the candidate box its split planes come from
/// (the global heuristic's grid cell, kept in doubled coordinates like PrimRef::center2 so that
/// no comparison rounds), its region (the root box cut by the clip planes above it: what a ray
/// must cross to reach it) and its depth.
struct NodeTask {
  std::uint32_t begin = 0, end = 0;
  BBox candidate2;
  BBox region;
  std::uint32_t depth = 0;

  std::uint32_t size() const { return end - begin; }
};

/// The root task over all refs: candidate box = the scene's box.
NodeTask root_task(std::span<const PrimRef> refs);

/// What a task became. For an inner node, refs[begin, left.end) went left and
/// refs[right.begin, end) went right.
struct NodeSplit {
  bool is_leaf = true;
  int axis = 0;
  float clip_left = 0.0f;   ///< max of the left refs' boxes along axis
  float clip_right = 0.0f;  ///< min of the right refs' boxes along axis
  NodeTask left, right;
};

/// Decides and performs the split of `task` over `refs` (the whole array; the task names its
/// range). Never produces an empty child: when a plane would leave one side empty, the candidate
/// box shrinks to the occupied half and the choice is made again (W&K sec. 2.1), so no useless
/// node is emitted.
NodeSplit split_node(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config);

}  // namespace bihrt
