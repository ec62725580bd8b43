// SortedBuild: the global heuristic's tree over triangles sorted by key (global_grid.hpp).
//
// A node's triangles are a contiguous range of the sorted items, its split bit is the highest
// bit in which the range's first and last keys differ, and the split point is the first item
// with that bit set. Clip planes come from the children's boxes, returned bottom-up. Nothing
// moves after the sort, except below the grid's finest cell, where PartitionBuild takes over.
//
// Where the triangles come from is the Source's business, so that a frame of the eager
// strategy can go from blended vertices to leaves without an array of PrimRefs in between.
// A Source offers:
//   PrimRef ref(std::uint32_t index) const;
//       the ref of triangle `index`, its key set (only for refs that share the finest cell);
//   BBox fill_slot(std::uint32_t slot, std::uint32_t index);
//       puts triangle `index` into leaf slot `slot` (tree.prim_ids and whatever else the
//       source keeps in leaf order) and returns the triangle's box;
//   void fill_slots_by_id(std::uint32_t begin, std::uint32_t end);
//       the rest of fill_slot's work for slots whose ids a PartitionBuild has written;
//   void prefetch(std::uint32_t index) const;
//       a hint that fill_slot(_, index) comes soon.
#pragma once

#include <tbb/parallel_invoke.h>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <span>

#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/global_grid.hpp"
#include "key_sort.hpp"
#include "partition_build.hpp"
#include "slot_block.hpp"

namespace bihrt::detail {

/// The most node slots a build over n triangles uses: every inner node has two non-empty
/// children, so 2n - 1 nodes, plus a partly used block of slots per parallel task.
inline std::size_t max_node_slots(std::size_t n, const BihConfig& config) {
  const std::size_t blocks = 2 * n / std::max(config.parallel_threshold, 1u) + 2;
  return 2 * n + kBlockSlots * blocks;
}

/// Readies `tree` for a build over n triangles within `bounds`: room for the worst case
/// (max_node_slots) and for the ids; an empty tree is one empty leaf. Storage is reused, so a
/// rebuild every frame does not allocate. The node array only grows: it may come back from
/// add_empty_space_cuts() (which swaps in an array of its own) larger, and growing it again
/// would rewrite the tail.
inline void start_tree(std::size_t n, const BBox& bounds, const BihConfig& config, BihTree& tree) {
  tree.bounds = bounds;
  tree.nodes.resize(std::max(tree.nodes.size(), max_node_slots(n, config)));
  tree.prim_ids.resize(n);
  tree.node_count = tree.node_slots = 1;
  tree.nodes[0] = BihNode::leaf(0, 0);
}

template <class Source>
class SortedBuild {
 public:
  /// `sorted` holds keyed_index() items sorted by key; `cell_refs` is room for one ref per
  /// item, used only where refs share the finest cell.
  SortedBuild(std::span<const std::uint64_t> sorted, Source& source, std::span<PrimRef> cell_refs,
              std::span<NodeFacts> facts, const BihConfig& config, const GlobalGrid& grid,
              BihTree& tree)
      : sorted_(sorted),
        source_(source),
        cell_refs_(cell_refs),
        facts_(facts),
        config_(config),
        grid_(grid),
        tree_(tree),
        within_cell_(cell_refs, HeuristicSplitter{config, grid}, config.parallel_threshold, tree,
                     node_slots_) {}

  /// Builds the whole tree (readied by start_tree), setting its node count and slot extent.
  void run() {
    Block block;
    Subtree root;
    build(0, 0, std::uint32_t(sorted_.size()), 0, block, root);
    tree_.node_count = root.nodes;
    tree_.node_slots = node_slots_.load();
  }

 private:
  using Block = SlotBlock;
  struct Subtree {
    BBox box;
    std::uint32_t nodes;
    std::uint32_t height;
  };

  /// Leaves fill their slots in increasing order, so a leaf can ask for the triangle this many
  /// slots ahead before it is needed: the triangles are scattered over memory in key order.
  static constexpr std::uint32_t kPrefetchDistance = 24;
  /// first_with_bit() searches down to a range of at most this many items, then counts.
  static constexpr std::uint32_t kCountedRange = 256;

  std::uint32_t key(std::uint32_t i) const { return key_of(sorted_[i]); }

  /// Builds node `index` over sorted[begin, end) into `out`. (An out-parameter, not a return
  /// value: the caller would read a returned box with wide loads from the callee's narrow
  /// stores, a store-forwarding stall that cost a fifth of the build.)
  void build(std::uint32_t index, std::uint32_t begin, std::uint32_t end, std::uint32_t depth,
             Block& block, Subtree& out) {
    if (end - begin <= config_.max_leaf_size || depth >= config_.max_depth)
      return leaf(index, begin, end, out);
    const std::uint32_t differing = key(begin) ^ key(end - 1);
    if (differing == 0) return within_cell(index, begin, end, depth, out);
    const int bit = split_bit(differing);
    const std::uint32_t middle = first_with_bit(begin, end, std::uint64_t(1) << (32 + bit));
    const std::uint32_t left = block.claim_pair(node_slots_);
    Subtree right;
    if (end - begin > config_.parallel_threshold) {
      build_in_parallel(left, begin, middle, end, depth + 1, block, out, right);
    } else {
      build(left, begin, middle, depth + 1, block, out);
      build(left + 1, middle, end, depth + 1, block, right);
    }
    const int axis = grid_.axis_of_bit(bit);
    tree_.nodes[index] = BihNode::inner(axis, left, out.box.max[axis], right.box.min[axis]);
    out.box.extend(right.box);
    out.nodes += 1 + right.nodes;
    out.height = 1 + std::max(out.height, right.height);
    facts_[index] = {out.box, end - begin, out.height};
  }

  /// The children `left` and `left + 1` of a large node as two parallel tasks. Kept out of
  /// line: the task machinery would otherwise bloat the stack frame of every serial call.
  [[gnu::noinline]] void build_in_parallel(std::uint32_t left, std::uint32_t begin,
                                           std::uint32_t middle, std::uint32_t end,
                                           std::uint32_t depth, Block& block, Subtree& out_left,
                                           Subtree& out_right) {
    Block right_block;
    tbb::parallel_invoke([&] { build(left, begin, middle, depth, block, out_left); },
                         [&] { build(left + 1, middle, end, depth, right_block, out_right); });
  }

  /// The first item in [begin, end) with `item_bit` set; items without it all come first.
  /// Neither step branches on the data, where a predictor would guess wrong half the time: a
  /// binary search by masked steps narrows the range, then its items are counted (a loop the
  /// compiler vectorises). Counting also spares the searches of small nodes, the most of them,
  /// the cache misses of their first probes.
  std::uint32_t first_with_bit(std::uint32_t begin, std::uint32_t end,
                               std::uint64_t item_bit) const {
    const std::uint64_t* base = sorted_.data() + begin;
    std::uint32_t count = end - begin;
    while (count > kCountedRange) {
      const std::uint32_t half = count / 2;
      base += half & (0u - std::uint32_t((base[half - 1] & item_bit) == 0));
      count -= half;
    }
    std::uint32_t clear = 0;
    for (std::uint32_t i = 0; i < count; ++i) clear += (base[i] & item_bit) == 0 ? 1 : 0;
    return std::uint32_t(base - sorted_.data()) + clear;
  }

  void leaf(std::uint32_t index, std::uint32_t begin, std::uint32_t end, Subtree& out) {
    BBox box;
    for (std::uint32_t i = begin; i < end; ++i) {
      if (i + kPrefetchDistance < sorted_.size())
        source_.prefetch(index_of(sorted_[i + kPrefetchDistance]));
      box.extend(source_.fill_slot(i, index_of(sorted_[i])));
    }
    tree_.nodes[index] = BihNode::leaf(begin, end - begin);
    facts_[index] = {box, end - begin, 0};
    out = {box, 1, 0};
  }

  /// Refs that share the finest cell are split by partitioning, as the lazy tree does.
  void within_cell(std::uint32_t index, std::uint32_t begin, std::uint32_t end, std::uint32_t depth,
                   Subtree& out) {
    BBox box;
    for (std::uint32_t i = begin; i < end; ++i) {
      cell_refs_[i] = source_.ref(index_of(sorted_[i]));
      box.extend(cell_refs_[i].lo).extend(cell_refs_[i].hi);
    }
    const NodeTask task{begin, end, key(begin), key(begin), tree_.bounds, depth, box};
    const std::uint32_t nodes = within_cell_.build(index, task);
    source_.fill_slots_by_id(begin, end);
    facts_[index] = {box, end - begin, NodeFacts::kUnknown};
    // A tree over n triangles in non-empty leaves is at most n - 1 levels deep.
    out = {box, nodes, std::min(end - begin - 1, config_.max_depth - depth)};
  }

  std::span<const std::uint64_t> sorted_;
  Source& source_;
  std::span<PrimRef> cell_refs_;
  std::span<NodeFacts> facts_;
  const BihConfig& config_;
  const GlobalGrid& grid_;
  BihTree& tree_;
  std::atomic<std::uint32_t> node_slots_{1};
  PartitionBuild<HeuristicSplitter> within_cell_;
};

/// The global heuristic's tree from scratch.items (keyed_index() items, unsorted), over the
/// triangles of `source`: the sort, then the walk.
template <class Source>
void sort_and_build(BihBuildScratch& scratch, Source& source, const BihConfig& config,
                    const GlobalGrid& grid, BihTree& tree) {
  sort_by_key(scratch.items, scratch.items_tmp, grid.key_bits());
  scratch.cell_refs.resize(scratch.items.size());
  // Grows only, like the node array it runs beside.
  scratch.node_facts.resize(
      std::max(scratch.node_facts.size(), max_node_slots(scratch.items.size(), config)));
  SortedBuild(scratch.items, source, scratch.cell_refs, scratch.node_facts, config, grid, tree)
      .run();
}

}  // namespace bihrt::detail
