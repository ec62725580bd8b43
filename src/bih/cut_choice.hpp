// The per-node decision of the empty-space cuts (empty_space_cuts.hpp): which sides of a node's
// region to cut off, and how a chain of cuts is written above the node. The conversion step
// applies it to every node of a built tree, the lazy tree (lazy_bih.hpp) to each node as it
// builds it, so both trees cut the same nodes at the same planes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_node.hpp"

namespace bihrt::detail {

/// One cut above a node: along `axis`, everything at or above (`below` true) or at or below
/// `plane`, which is `overhang` of the region's extent from the region's side.
struct Cut {
  int axis;
  bool below;
  float plane;
  float overhang;
};

/// Nodes with fewer triangles get no cuts.
inline std::uint32_t min_cut_triangles(const EmptySpaceCutConfig& config) {
  return std::max(config.min_triangles, 1u);
}

/// The cuts above a node of `triangles` triangles within `box` and region `region`: every side
/// that overhangs by more than the configured fraction, widest first, at most `limit` of them;
/// none for a node of fewer than min_cut_triangles().
inline std::uint32_t choose_cuts(const BBox& region, const BBox& box, std::uint32_t triangles,
                                 const EmptySpaceCutConfig& config, std::uint32_t limit,
                                 Cut (&cuts)[6]) {
  if (triangles < min_cut_triangles(config)) return 0;
  std::uint32_t count = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const float extent = region.max[axis] - region.min[axis];
    const float least = config.min_overhang * extent;
    const float below = box.min[axis] - region.min[axis];
    const float above = region.max[axis] - box.max[axis];
    // Overhangs compared in units of this axis's extent, without dividing by it.
    if (below > least) cuts[count++] = {axis, true, box.min[axis], below / extent};
    if (above > least) cuts[count++] = {axis, false, box.max[axis], above / extent};
  }
  // Insertion sort: rarely more than two.
  for (std::uint32_t i = 1; i < count; ++i)
    for (std::uint32_t j = i; j > 0 && cuts[j].overhang > cuts[j - 1].overhang; --j)
      std::swap(cuts[j], cuts[j - 1]);
  return std::min(count, limit);
}

/// Writes `cut` into nodes[slot], its children at `pair` and `pair + 1`, the one on the cut-off
/// side an empty leaf; narrows `region` to the kept side. Returns the kept child's slot, where
/// the next cut or the node itself goes.
inline std::uint32_t write_cut(const Cut& cut, std::uint32_t slot, std::uint32_t pair,
                               BihNode* nodes, BBox& region) {
  if (cut.below) {
    nodes[slot] = BihNode::cut_below(cut.axis, pair, cut.plane);
    nodes[pair] = BihNode::leaf(0, 0);
    region.min[cut.axis] = cut.plane;
    return pair + 1;
  }
  nodes[slot] = BihNode::cut_above(cut.axis, pair, cut.plane);
  nodes[pair + 1] = BihNode::leaf(0, 0);
  region.max[cut.axis] = cut.plane;
  return pair;
}

/// The node at the end of the chain of cuts that starts at `index` (`index` itself if it is
/// no cut).
inline std::uint32_t below_cuts(const BihNode* nodes, std::uint32_t index) {
  while (nodes[index].is_cut()) index = nodes[index].kept_child();
  return index;
}

}  // namespace bihrt::detail
