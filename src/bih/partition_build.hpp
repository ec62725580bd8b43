// PartitionBuild: a subtree built by repeated splits, partitioning its refs in place. With
// split_node() (node_split.hpp) it builds SAH trees, and global-heuristic nodes below the grid's
// finest cell; with the temporal SAH's splitter (temporal_sah.cpp), keyframe-pair trees whose
// nodes carry their regions at several times.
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

/// The splitter of split_node(): the config's heuristic.
struct HeuristicSplitter {
  using Task = NodeTask;
  const BihConfig& config;
  const GlobalGrid& grid;

  NodeSplit operator()(std::span<PrimRef> refs, const NodeTask& task) const {
    return split_node(refs, task, config, grid);
  }
};

/// A Splitter has a Task type (a NodeTask, or one derived from it that carries more down the
/// tree) and returns, for a task, a split with NodeSplit's is_leaf, axis and clip planes and
/// children of its Task type. Child pairs are claimed from a shared atomic counter; within a
/// task the claims are depth-first, which keeps a subtree's nodes together.
template <class Splitter>
class PartitionBuild {
 public:
  using Task = typename Splitter::Task;

  PartitionBuild(std::span<PrimRef> refs, Splitter splitter, std::uint32_t parallel_threshold,
                 BihTree& tree, std::atomic<std::uint32_t>& node_slots)
      : refs_(refs),
        splitter_(splitter),
        parallel_threshold_(parallel_threshold),
        tree_(tree),
        node_slots_(node_slots) {}

  /// Builds node `index` over the task, writing the ids of its leaves' slots into
  /// tree.prim_ids, and returns the number of nodes of its subtree.
  std::uint32_t build(std::uint32_t index, const Task& task) {
    const auto split = splitter_(refs_, task);
    if (split.is_leaf) {
      for (std::uint32_t i = task.begin; i < task.end; ++i) tree_.prim_ids[i] = refs_[i].prim;
      tree_.nodes[index] = BihNode::leaf(task.begin, task.size());
      return 1;
    }
    const std::uint32_t left = node_slots_.fetch_add(2, std::memory_order_relaxed);
    tree_.nodes[index] = BihNode::inner(split.axis, left, split.clip_left, split.clip_right);
    std::uint32_t left_nodes = 0, right_nodes = 0;
    if (task.size() > parallel_threshold_) {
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
  Splitter splitter_;
  std::uint32_t parallel_threshold_;
  BihTree& tree_;
  std::atomic<std::uint32_t>& node_slots_;
};

}  // namespace bihrt::detail
