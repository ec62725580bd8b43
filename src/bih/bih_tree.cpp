#include "bihrt/bih/bih_tree.hpp"

#include <tbb/task_group.h>
#include <atomic>
#include <cassert>

#include "bihrt/bih/node_split.hpp"

namespace bihrt {

namespace {

/// Recursive build state shared by the parallel tasks. Child pairs are claimed from an atomic
/// counter; within a task the claims are depth-first, which keeps a subtree's nodes together.
class EagerBuild {
 public:
  EagerBuild(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree)
      : refs_(refs), config_(config), tree_(tree) {}

  /// Builds the tree of the root task and returns its node count.
  std::uint32_t run(const NodeTask& task) {
    build(0, task);
    tasks_.wait();
    return node_count_.load();
  }

 private:
  void build(std::uint32_t index, const NodeTask& task) {
    const NodeSplit split = split_node(refs_, task, config_);
    if (split.is_leaf) {
      for (std::uint32_t i = task.begin; i < task.end; ++i) tree_.prim_ids[i] = refs_[i].prim;
      tree_.nodes[index] = BihNode::leaf(task.begin, task.size());
      return;
    }
    const std::uint32_t left = node_count_.fetch_add(2, std::memory_order_relaxed);
    tree_.nodes[index] = BihNode::inner(split.axis, left, split.clip_left, split.clip_right);
    if (task.size() > config_.parallel_threshold) {
      tasks_.run([this, left, t = split.left] { build(left, t); });
      build(left + 1, split.right);
    } else {
      build(left, split.left);
      build(left + 1, split.right);
    }
  }

  std::span<PrimRef> refs_;
  const BihConfig& config_;
  BihTree& tree_;
  std::atomic<std::uint32_t> node_count_{1};
  tbb::task_group tasks_;
};

}  // namespace

void build_bih(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree) {
  assert(refs.size() <= BihNode::kMaxIndex / 2);
  const NodeTask root = root_task(refs);
  tree.bounds = BBox{root.candidate2.min * 0.5f, root.candidate2.max * 0.5f};
  // Every inner node has two non-empty children, so n refs make at most 2n - 1 nodes.
  tree.nodes.resize(std::max<std::size_t>(1, 2 * refs.size()));
  tree.prim_ids.resize(refs.size());
  tree.node_count = 1;
  if (refs.empty()) {
    tree.nodes[0] = BihNode::leaf(0, 0);
    return;
  }
  tree.node_count = EagerBuild(refs, config, tree).run(root);
}

}  // namespace bihrt
