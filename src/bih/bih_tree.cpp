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
                 BihTree& tree, std::atomic<std::uint32_t>& node_slots)
      : refs_(refs), config_(config), grid_(grid), tree_(tree), node_slots_(node_slots) {}

  /// Builds node `index` over the task and returns the number of nodes of its subtree.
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

/// The global heuristic on sorted keys (see global_grid.hpp): a node's refs are a contiguous
/// range of the sorted array, its split bit is the highest bit in which the range's first and
/// last keys differ, and the split point is found by binary search. Clip planes come from the
/// children's boxes, returned bottom-up. No ref moves after the sort, except below the grid's
/// finest cell, where PartitionBuild takes over.
class SortedBuild {
 public:
  /// Parallel tasks claim node slots in blocks of this many, so that two threads neither
  /// contend for one counter per node nor write neighbouring nodes of one cache line.
  static constexpr std::uint32_t kBlockSlots = 128;

  /// Slots needed for n refs: 2n - 1 nodes, plus a partly used block per parallel task.
  static std::size_t slots_needed(std::size_t n, const BihConfig& config) {
    return 2 * n + kBlockSlots * (2 * n / std::max(config.parallel_threshold, 1u) + 2);
  }

  SortedBuild(std::span<PrimRef> sorted, std::span<const std::uint32_t> keys,
              const BihConfig& config, const GlobalGrid& grid, BihTree& tree)
      : sorted_(sorted),
        keys_(keys),
        config_(config),
        grid_(grid),
        tree_(tree),
        within_cell_(sorted, config, grid, tree, node_slots_) {}

  /// Builds the whole tree, setting its node count and slot extent.
  void run() {
    bounds_ = tree_.bounds;
    Block block;
    tree_.node_count = build(0, 0, std::uint32_t(sorted_.size()), 0, block).nodes;
    tree_.node_slots = node_slots_.load();
  }

 private:
  /// Slots [next, end) claimed by one task.
  struct Block {
    std::uint32_t next = 0, end = 0;
  };
  struct Subtree {
    BBox box;
    std::uint32_t nodes;
  };

  std::uint32_t claim_pair(Block& block) {
    if (block.next == block.end) {
      block.next = node_slots_.fetch_add(kBlockSlots, std::memory_order_relaxed);
      block.end = block.next + kBlockSlots;
    }
    const std::uint32_t left = block.next;
    block.next += 2;
    return left;
  }

  /// Builds node `index` over sorted[begin, end).
  Subtree build(std::uint32_t index, std::uint32_t begin, std::uint32_t end, std::uint32_t depth,
                Block& block) {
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
    const std::uint32_t left = claim_pair(block);
    Subtree l, r;
    if (end - begin > config_.parallel_threshold) {
      Block right_block;
      tbb::parallel_invoke([&] { l = build(left, begin, middle, depth + 1, block); },
                           [&] { r = build(left + 1, middle, end, depth + 1, right_block); });
    } else {
      l = build(left, begin, middle, depth + 1, block);
      r = build(left + 1, middle, end, depth + 1, block);
    }
    const int axis = grid_.axis_of_bit(bit);
    tree_.nodes[index] = BihNode::inner(axis, left, l.box.max[axis], r.box.min[axis]);
    return {l.box.extend(r.box), 1 + l.nodes + r.nodes};
  }

  BBox box_of(std::uint32_t begin, std::uint32_t end) const {
    BBox box;
    for (std::uint32_t i = begin; i < end; ++i) box.extend(sorted_[i].lo).extend(sorted_[i].hi);
    return box;
  }

  Subtree leaf(std::uint32_t index, std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t i = begin; i < end; ++i) tree_.prim_ids[i] = sorted_[i].prim;
    tree_.nodes[index] = BihNode::leaf(begin, end - begin);
    return {box_of(begin, end), 1};
  }

  /// Refs that share the finest cell are split by partitioning, as the lazy tree does.
  Subtree within_cell(std::uint32_t index, std::uint32_t begin, std::uint32_t end,
                      std::uint32_t depth) {
    const std::uint32_t nodes =
        within_cell_.build(index, {begin, end, keys_[begin], keys_[begin], bounds_, depth});
    return {box_of(begin, end), nodes};
  }

  std::span<PrimRef> sorted_;
  std::span<const std::uint32_t> keys_;
  const BihConfig& config_;
  const GlobalGrid& grid_;
  BihTree& tree_;
  BBox bounds_;
  std::atomic<std::uint32_t> node_slots_{1};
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
  tree.nodes.resize(std::max<std::size_t>(1, SortedBuild::slots_needed(refs.size(), config)));
  tree.prim_ids.resize(refs.size());
  tree.node_count = tree.node_slots = 1;
  if (refs.empty()) {
    tree.nodes[0] = BihNode::leaf(0, 0);
    return;
  }
  const GlobalGrid grid(tree.bounds);
  assign_keys(refs, grid);
  if (config.heuristic == SplitHeuristic::kGlobal) {
    sort_by_key(refs, scratch);
    SortedBuild(scratch.sorted, scratch.sorted_keys, config, grid, tree).run();
    return;
  }
  std::atomic<std::uint32_t> node_slots{1};
  tree.node_count =
      PartitionBuild(refs, config, grid, tree, node_slots).build(0, root_task(refs, tree.bounds));
  tree.node_slots = node_slots.load();
}

void build_bih(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree) {
  BihBuildScratch scratch;
  build_bih(refs, config, tree, scratch);
}

}  // namespace bihrt
