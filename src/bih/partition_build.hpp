// PartitionBuild: a subtree built by repeated split_node() (node_split.hpp), partitioning its
// refs in place. It builds SAH trees, and global-heuristic nodes below the grid's finest cell.
#pragma once

#include <tbb/parallel_invoke.h>
#include <atomic>
#include <cstdint>
#include <span>

#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"

namespace bihrt::detail {

/// Child pairs are claimed from a shared atomic counter; within a task the claims are
/// depth-first, which keeps a subtree's nodes together.
class PartitionBuild {
 public:
  PartitionBuild(std::span<PrimRef> refs, const BihConfig& config, const GlobalGrid& grid,
                 BihTree& tree, std::atomic<std::uint32_t>& node_slots)
      : refs_(refs), config_(config), grid_(grid), tree_(tree), node_slots_(node_slots) {}

  /// Builds node `index` over the task, writing the ids of its leaves' slots into
  /// tree.prim_ids, and returns the number of nodes of its subtree.
  std::uint32_t build(std::uint32_t index, const NodeTask& task) {
    const NodeSplit split = split_node(refs_, task, config_, grid_);
    if (split.is_leaf) {
      for (std::uint32_t i = task.begin; i < task.end; ++i) tree_.prim_ids[i] = refs_[i].prim;
      tree_.nodes[index] = BihNode::leaf(task.begin, task.size());
      return 1;
    }
    const std::uint32_t left = node_slots_.fetch_add(2, std::memory_order_relaxed);
    tree_.nodes[index] = BihNode::inner(split.axis, left, split.clip_left, split.clip_right);
    std::uint32_t left_nodes = 0, right_nodes = 0;
    if (task.size() > config_.parallel_threshold) {
      tbb::parallel_invoke([&] { left_nodes = build(left, split.left); },
                           [&] { right_nodes = build(left + 1, split.right); });
    } else {
      left_nodes = build(left, split.left);
      right_nodes = build(left + 1, split.right);
    }
    return 1 + left_nodes + right_nodes;
  }

 private:
  std::span<PrimRef> refs_;
  const BihConfig& config_;
  const GlobalGrid& grid_;
  BihTree& tree_;
  std::atomic<std::uint32_t>& node_slots_;
};

}  // namespace bihrt::detail
