// One step of BIH construction: deciding what a node over a range of PrimRefs becomes, and
// partitioning the range in place. The lazy tree applies it to one node when the first ray
// reaches that node; the eager builder uses it for SAH trees and below the global grid's finest
// cell. Splits follow the same rules as the eager builder's sorted path, so eager and lazy
// trees hold the same triangles in every node.
#pragma once

#include <cstdint>
#include <span>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/prim_ref.hpp"

namespace bihrt {

/// A node waiting to be built: its range of refs, the OR and AND of their global-heuristic keys
/// (the bits where they differ are the splits still to come), its region (the root box cut by
/// the clip planes above it: what a ray must cross to reach it, which the SAH weighs), its
/// depth and the box of its refs (which the lazy tree's empty-space cuts compare with the
/// region; a split gathers it for its children while it partitions).
struct NodeTask {
  std::uint32_t begin = 0, end = 0;
  std::uint32_t key_or = 0, key_and = ~0u;
  BBox region;
  std::uint32_t depth = 0;
  BBox box;

  std::uint32_t size() const { return end - begin; }
};

/// What a split gathers of the refs on one side: the union of their boxes (whose sides on the
/// split axis are the clip planes) and the OR and AND of their keys (the child's task's).
struct RefsSummary {
  BBox box;
  std::uint32_t key_or = 0, key_and = ~0u;

  RefsSummary& merge(const RefsSummary& other) {
    box.extend(other.box);
    key_or |= other.key_or, key_and &= other.key_and;
    return *this;
  }
  /// One ref more, as make_keyed_prim_refs() gathers them. (The partitions' four-wide
  /// detail::SideFacts in its place made that pass 1.5x slower: `bih_build_bench
  /// --benchmark_filter=prepare/lazy/`, Ben 0.44 against 0.70 ms, alternated twice.)
  RefsSummary& add(const PrimRef& ref) {
    box.extend(BBox{ref.lo, ref.hi});
    key_or |= ref.key, key_and &= ref.key;
    return *this;
  }
};

/// The root task over all refs, whose keys must be set; `bounds`, the root's region, holds them
/// all.
NodeTask root_task(std::span<const PrimRef> refs, const BBox& bounds);
/// The same task from the `count` refs' summary, where their maker gathered it as it made them
/// (make_keyed_prim_refs()): no pass of its own over the refs.
NodeTask root_task(std::uint32_t count, const RefsSummary& summary, const BBox& bounds);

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
/// range). Global heuristic: the first key bit on which the node's refs differ (see
/// global_grid.hpp), so no split leaves a side empty; SAH: the cheapest binned plane. Never
/// produces an empty child.
NodeSplit split_node(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config,
                     const GlobalGrid& grid);

/// The global heuristic's split bit of a node whose keys differ in `differing_bits` (non-zero).
inline int split_bit(std::uint32_t differing_bits) {
  return 31 - __builtin_clz(differing_bits);
}

}  // namespace bihrt
