// The partition of one node's refs under the global heuristic, inline. split_node()
// (node_split.hpp) is the entry point; the lazy tree's node build calls split_node_inline()
// instead, so that the split is not returned across a call: returned, its child tasks were
// written in small stores and read back in 64-byte loads, which the CPU cannot forward, and
// inlined the lazy frames of the hand at 200x200 run 3% faster.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <span>
#include <utility>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/ray.hpp"
#include "sah_binning.hpp"

namespace bihrt::detail {

/// What a partition gathers of the refs on one side: the union of their boxes and the OR and
/// AND of their keys. A ref is two halves of four 32-bit words, its lo corner and prim, then its
/// hi corner and key (prim_ref.hpp), and each half is taken whole: one min, one max, one OR and
/// one AND per ref, where BBox::extend and the key bits took a dozen scalar operations and as
/// many shuffles (the lanes of the prim, and of the corners for the keys, mean nothing).
class SideFacts {
 public:
  void add(const PrimRef& ref) {
    Words lo_prim, hi_key;
    std::memcpy(&lo_prim, &ref, sizeof(Words));
    std::memcpy(&hi_key, reinterpret_cast<const char*>(&ref) + sizeof(Words), sizeof(Words));
    const auto lo = std::bit_cast<Floats>(lo_prim), hi = std::bit_cast<Floats>(hi_key);
    // BBox::extend's std::min(min, lo) and std::max(max, hi), NaN and all, lane by lane.
    min_ = lo < min_ ? lo : min_;
    max_ = hi > max_ ? hi : max_;
    or_ |= hi_key;
    and_ &= hi_key;
  }
  RefsSummary summary() const {
    return {{{min_[0], min_[1], min_[2]}, {max_[0], max_[1], max_[2]}}, or_[3], and_[3]};
  }

 private:
  using Floats = float __attribute__((vector_size(16)));
  using Words = std::uint32_t __attribute__((vector_size(16)));
  static_assert(offsetof(PrimRef, lo) == 0 && offsetof(PrimRef, prim) == 12 &&
                offsetof(PrimRef, hi) == 16 && offsetof(PrimRef, key) == 28);

  Floats min_ = {kInfinity, kInfinity, kInfinity, kInfinity};
  Floats max_ = {-kInfinity, -kInfinity, -kInfinity, -kInfinity};
  Words or_ = {0u, 0u, 0u, 0u};
  Words and_ = {~0u, ~0u, ~0u, ~0u};
};

/// The inner node that splits `task` on `axis` at `middle` (its left child's refs are
/// [task.begin, middle)), from what each side's refs gathered: both non-empty.
inline NodeSplit split_at(const NodeTask& task, int axis, std::uint32_t middle,
                          const RefsSummary& left, const RefsSummary& right) {
  NodeSplit split;
  split.is_leaf = false;
  split.axis = axis;
  split.clip_left = left.box.max[axis];
  split.clip_right = right.box.min[axis];
  split.left = {task.begin,  middle,         left.key_or, left.key_and,
                task.region, task.depth + 1, left.box};
  split.right = {middle,      task.end,       right.key_or, right.key_and,
                 task.region, task.depth + 1, right.box};
  split.left.region.max[axis] = std::min(split.left.region.max[axis], split.clip_left);
  split.right.region.min[axis] = std::max(split.right.region.min[axis], split.clip_right);
  return split;
}

/// Partitions refs[task.begin, task.end) by `goes_left(ref)` and gathers what the children
/// need: their boxes (whose sides on the axis are the clip planes) and key bounds. The axis is a
/// template parameter so that the loop, the hot spot of a lazy frame, reads its floats at fixed
/// offsets. A result with is_leaf set means every ref went to one side (and the range is
/// unchanged).
template <int kAxis, class GoesLeft>
NodeSplit partition_on_axis(std::span<PrimRef> refs, const NodeTask& task, GoesLeft goes_left) {
  SideFacts left, right;
  PrimRef* i = refs.data() + task.begin;
  PrimRef* j = refs.data() + task.end;
  for (;;) {
    while (i < j && goes_left(*i)) left.add(*i++);
    while (i < j && !goes_left(*(j - 1))) right.add(*--j);
    if (i >= j) break;
    std::swap(*i, *(j - 1));
  }
  const auto middle = static_cast<std::uint32_t>(i - refs.data());
  if (middle == task.begin || middle == task.end) return {};
  return split_at(task, kAxis, middle, left.summary(), right.summary());
}

/// partition_on_axis for an axis known at run time.
template <class GoesLeft>
NodeSplit partition(std::span<PrimRef> refs, const NodeTask& task, int axis, GoesLeft goes_left) {
  switch (axis) {
    case 0:
      return partition_on_axis<0>(refs, task, goes_left);
    case 1:
      return partition_on_axis<1>(refs, task, goes_left);
    default:
      return partition_on_axis<2>(refs, task, goes_left);
  }
}

/// Below the global grid's finest cell: halve the refs' centre bounds on their longest axis.
inline NodeSplit split_within_cell(std::span<PrimRef> refs, const NodeTask& task) {
  const BBox centers = center_bounds(refs, task);
  const int axis = largest_axis(centers.extent());
  const float plane = 0.5f * (centers.min[axis] + centers.max[axis]);
  // Coincident centres (duplicates) cannot be separated: the partition fails and so, a leaf.
  return partition(refs, task, axis, [=](const PrimRef& r) { return r.center2(axis) < plane; });
}

/// The global heuristic: split on the first key bit the node's refs differ in.
inline NodeSplit split_global(std::span<PrimRef> refs, const NodeTask& task,
                              const GlobalGrid& grid) {
  const std::uint32_t differing = task.key_or ^ task.key_and;
  if (differing == 0) return split_within_cell(refs, task);
  const int bit = split_bit(differing);
  const std::uint32_t mask = 1u << bit;
  return partition(refs, task, grid.axis_of_bit(bit),
                   [mask](const PrimRef& r) { return (r.key & mask) == 0; });
}

/// The binned SAH split (node_split.cpp).
NodeSplit split_sah(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config);

/// Whether `task` becomes a leaf whatever its refs: small enough, or as deep as trees go.
inline bool ends_in_leaf(const NodeTask& task, const BihConfig& config) {
  return task.size() <= leaf_size_limit(config) || task.depth >= config.max_depth;
}

/// split_node(), always inlined.
[[gnu::always_inline]] inline NodeSplit split_node_inline(std::span<PrimRef> refs,
                                                          const NodeTask& task,
                                                          const BihConfig& config,
                                                          const GlobalGrid& grid) {
  if (ends_in_leaf(task, config)) return {};
  if (config.heuristic == SplitHeuristic::kSah) return split_sah(refs, task, config);
  return split_global(refs, task, grid);
}

}  // namespace bihrt::detail
