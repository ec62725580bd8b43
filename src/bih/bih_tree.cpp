#include "bihrt/bih/bih_tree.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <algorithm>
#include <atomic>
#include <cassert>

#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"

namespace bihrt {

namespace {

/// Sorts `keys` (key in the high half, ref index in the low half) by key: an LSD radix sort in
/// 11-bit digits, linear in the count, the cost that replaces the per-level partitions.
void radix_sort_keys(std::vector<std::uint64_t>& keys, std::vector<std::uint64_t>& scratch) {
  constexpr int kDigitBits = 11;
  constexpr std::uint32_t kBuckets = 1u << kDigitBits;
  scratch.resize(keys.size());
  for (int shift = 32; shift < 32 + GlobalGrid::kMaxSteps; shift += kDigitBits) {
    std::uint32_t count[kBuckets] = {};
    for (std::uint64_t k : keys) ++count[(k >> shift) & (kBuckets - 1)];
    std::uint32_t offset = 0;
    for (std::uint32_t& c : count) offset += std::exchange(c, offset);
    for (std::uint64_t k : keys) scratch[count[(k >> shift) & (kBuckets - 1)]++] = k;
    keys.swap(scratch);
  }
}

/// Builds subtrees by repeated split_node(): SAH trees, and global-heuristic nodes below the
/// grid's finest cell. Child pairs are claimed from a shared atomic counter; within a task the
/// claims are depth-first, which keeps a subtree's nodes together.
class PartitionBuild {
 public:
  PartitionBuild(std::span<PrimRef> refs, const BihConfig& config, const GlobalGrid& grid,
                 BihTree& tree, std::atomic<std::uint32_t>& node_count)
      : refs_(refs), config_(config), grid_(grid), tree_(tree), node_count_(node_count) {}

  void build(std::uint32_t index, const NodeTask& task) {
    const NodeSplit split = split_node(refs_, task, config_, grid_);
    if (split.is_leaf) {
      for (std::uint32_t i = task.begin; i < task.end; ++i) tree_.prim_ids[i] = refs_[i].prim;
      tree_.nodes[index] = BihNode::leaf(task.begin, task.size());
      return;
    }
    const std::uint32_t left = node_count_.fetch_add(2, std::memory_order_relaxed);
    tree_.nodes[index] = BihNode::inner(split.axis, left, split.clip_left, split.clip_right);
    if (task.size() > config_.parallel_threshold)
      tbb::parallel_invoke([&] { build(left, split.left); }, [&] { build(left + 1, split.right); });
    else
      build(left, split.left), build(left + 1, split.right);
  }

 private:
  std::span<PrimRef> refs_;
  const BihConfig& config_;
  const GlobalGrid& grid_;
  BihTree& tree_;
  std::atomic<std::uint32_t>& node_count_;
};

/// The global heuristic on sorted keys (see global_grid.hpp): a node's refs are a contiguous
/// range of the sorted array, its split bit is the highest bit in which the range's first and
/// last keys differ, and the split point is found by binary search. Clip planes come from the
/// children's boxes, returned bottom-up. No ref moves after the sort, except below the grid's
/// finest cell, where PartitionBuild takes over.
class SortedBuild {
 public:
  SortedBuild(std::span<PrimRef> sorted, std::span<const std::uint32_t> keys,
              const BihConfig& config, const GlobalGrid& grid, BihTree& tree)
      : sorted_(sorted),
        keys_(keys),
        config_(config),
        grid_(grid),
        tree_(tree),
        within_cell_(sorted, config, grid, tree, node_count_) {}

  /// Builds the whole tree and returns its node count.
  std::uint32_t run(const BBox& bounds) {
    bounds_ = bounds;
    build(0, 0, std::uint32_t(sorted_.size()), 0);
    return node_count_.load();
  }

 private:
  /// Builds node `index` over sorted[begin, end) and returns the box of its refs.
  BBox build(std::uint32_t index, std::uint32_t begin, std::uint32_t end, std::uint32_t depth) {
    if (end - begin <= config_.max_leaf_size || depth >= config_.max_depth)
      return leaf(index, begin, end);
    const std::uint32_t differing = keys_[begin] ^ keys_[end - 1];
    if (differing == 0) return within_cell(index, begin, end, depth);
    const int bit = split_bit(differing);
    const std::uint32_t mask = 1u << bit;
    const auto keys = keys_.begin();
    const auto middle = static_cast<std::uint32_t>(
        std::partition_point(keys + begin, keys + end,
                             [mask](std::uint32_t k) { return (k & mask) == 0; }) -
        keys);
    const std::uint32_t left = node_count_.fetch_add(2, std::memory_order_relaxed);
    BBox left_box, right_box;
    if (end - begin > config_.parallel_threshold) {
      tbb::parallel_invoke([&] { left_box = build(left, begin, middle, depth + 1); },
                           [&] { right_box = build(left + 1, middle, end, depth + 1); });
    } else {
      left_box = build(left, begin, middle, depth + 1);
      right_box = build(left + 1, middle, end, depth + 1);
    }
    const int axis = grid_.axis_of_bit(bit);
    tree_.nodes[index] = BihNode::inner(axis, left, left_box.max[axis], right_box.min[axis]);
    return left_box.extend(right_box);
  }

  BBox box_of(std::uint32_t begin, std::uint32_t end) const {
    BBox box;
    for (std::uint32_t i = begin; i < end; ++i) box.extend(sorted_[i].lo).extend(sorted_[i].hi);
    return box;
  }

  BBox leaf(std::uint32_t index, std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i) tree_.prim_ids[i] = sorted_[i].prim;
    tree_.nodes[index] = BihNode::leaf(begin, end - begin);
    return box_of(begin, end);
  }

  /// Refs that share the finest cell are split by partitioning, as the lazy tree does.
  BBox within_cell(std::uint32_t index, std::uint32_t begin, std::uint32_t end,
                   std::uint32_t depth) {
    within_cell_.build(index, {begin, end, keys_[begin], keys_[begin], bounds_, depth});
    return box_of(begin, end);
  }

  std::span<PrimRef> sorted_;
  std::span<const std::uint32_t> keys_;
  const BihConfig& config_;
  const GlobalGrid& grid_;
  BihTree& tree_;
  BBox bounds_;
  std::atomic<std::uint32_t> node_count_{1};
  PartitionBuild within_cell_;
};

/// Sorts the refs by key into scratch.sorted, with their keys in scratch.sorted_keys.
void sort_by_key(std::span<const PrimRef> refs, BihBuildScratch& scratch) {
  scratch.pairs.resize(refs.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, refs.size(), 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      scratch.pairs[i] = (std::uint64_t(refs[i].key) << 32) | i;
  });
  radix_sort_keys(scratch.pairs, scratch.pairs_tmp);
  scratch.sorted.resize(refs.size());
  scratch.sorted_keys.resize(refs.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, refs.size(), 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      scratch.sorted[i] = refs[scratch.pairs[i] & 0xFFFFFFFFu];
      scratch.sorted_keys[i] = std::uint32_t(scratch.pairs[i] >> 32);
    }
  });
}

}  // namespace

void build_bih(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree,
               BihBuildScratch& scratch) {
  assert(refs.size() <= BihNode::kMaxIndex / 2);
  tree.bounds = bounds_of(refs);
  // Every inner node has two non-empty children, so n refs make at most 2n - 1 nodes.
  tree.nodes.resize(std::max<std::size_t>(1, 2 * refs.size()));
  tree.prim_ids.resize(refs.size());
  tree.node_count = 1;
  if (refs.empty()) {
    tree.nodes[0] = BihNode::leaf(0, 0);
    return;
  }
  const GlobalGrid grid(tree.bounds);
  assign_keys(refs, grid);
  if (config.heuristic == SplitHeuristic::kGlobal) {
    sort_by_key(refs, scratch);
    tree.node_count =
        SortedBuild(scratch.sorted, scratch.sorted_keys, config, grid, tree).run(tree.bounds);
    return;
  }
  std::atomic<std::uint32_t> node_count{1};
  PartitionBuild(refs, config, grid, tree, node_count).build(0, root_task(refs, tree.bounds));
  tree.node_count = node_count.load();
}

void build_bih(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree) {
  BihBuildScratch scratch;
  build_bih(refs, config, tree, scratch);
}

}  // namespace bihrt
