#include "bihrt/bih/empty_space_cuts.hpp"

#include <tbb/parallel_invoke.h>
#include <algorithm>
#include <atomic>
#include <cassert>

#include "bihrt/bih/traversal.hpp"
#include "cut_choice.hpp"
#include "scratch_growth.hpp"
#include "slot_block.hpp"

namespace bihrt {

namespace {

/// The top levels, 2^kParallelDepth subtrees, are passed over as parallel tasks.
constexpr std::uint32_t kParallelDepth = 5;
using detail::Cut;
using detail::kBlockSlots;

/// The box of the triangle in a leaf slot, from the triangles in slot order.
struct TriangleBox {
  std::span<const TriangleVertices> slots;
  BBox operator()(std::uint32_t slot) const {
    const TriangleVertices& v = slots[slot];
    return BBox::of_point(v.a).extend(v.b).extend(v.c);
  }
};

/// The two passes over one tree. `SlotBox` gives the box of the triangle in a leaf slot.
template <class SlotBox>
class CutPass {
 public:
  /// Over `tree`, writing to and reading from `facts`, indexed as tree's nodes.
  CutPass(const BihTree& tree, SlotBox slot_box, std::span<NodeFacts> facts,
          const EmptySpaceCutConfig& config, EmptySpaceCutScratch& scratch)
      : in_(tree.nodes), slot_box_(slot_box), facts_(facts), config_(config), scratch_(scratch) {}

  using Block = detail::SlotBlock;

  /// What the bottom-up pass returns of a subtree.
  struct Subtree {
    BBox box;
    std::uint32_t triangles = 0;
    std::uint32_t height = 0;
    std::uint32_t nodes = 0;    ///< nodes, cuts not counted
    std::uint32_t can_cut = 0;  ///< nodes with enough triangles to be cut
  };

  /// Bottom-up: the facts of node `index` and everything below it, into `out` (an
  /// out-parameter for the reason given at SortedBuild::build).
  void gather(std::uint32_t index, std::uint32_t depth, Subtree& out) {
    index = detail::below_cuts(in_.data(), index);  // a tree cut before, then refitted
    const BihNode& node = in_[index];
    if (node.is_leaf()) {
      out = {};
      for (std::uint32_t s = node.first_prim(); s < node.first_prim() + node.prim_count(); ++s)
        out.box.extend(slot_box_(s));
      out.triangles = node.prim_count();
      out.nodes = 1;
    } else {
      Subtree right;
      if (depth < kParallelDepth) {
        gather_in_parallel(node, depth + 1, out, right);
      } else {
        gather(node.left_child(), depth + 1, out);
        gather(node.right_child(), depth + 1, right);
      }
      out.box.extend(right.box);
      out.triangles += right.triangles;
      out.height = 1 + std::max(out.height, right.height);
      out.nodes += 1 + right.nodes;
      out.can_cut += right.can_cut;
    }
    if (out.triangles >= min_triangles()) ++out.can_cut;
    facts_[index] = {out.box, out.triangles, out.height};
  }

  /// Top-down: writes node `index` of the input, with the cuts it gets, at slot `slot` of the
  /// new array and its subtree below; `region` is its region there and `depth` its depth, cuts
  /// counted. Returns the nodes written.
  std::uint32_t emit(std::uint32_t index, std::uint32_t slot, BBox region, std::uint32_t depth,
                     std::uint32_t uncut_depth, Block& block) {
    index = detail::below_cuts(in_.data(), index);
    const BihNode& node = in_[index];
    std::uint32_t written = 1;
    // Most nodes are leaves too small for cuts, which their node tells without their facts
    // (a cache miss each).
    if (!node.is_leaf() || node.prim_count() >= min_triangles())
      written += add_cuts(index, uncut_depth, slot, region, depth, block);
    if (node.is_leaf()) {
      out()[slot] = node;
      return written;
    }
    const std::uint32_t pair = block.claim_pair(slots_);
    const int axis = node.axis();
    out()[slot] = BihNode::inner(axis, pair, node.clip_left(), node.clip_right());
    BBox left = region, right = region;
    left.max[axis] = std::min(left.max[axis], node.clip_left());
    right.min[axis] = std::max(right.min[axis], node.clip_right());
    if (uncut_depth < kParallelDepth)
      return written + emit_in_parallel(node, pair, left, right, depth + 1, uncut_depth + 1, block);
    written += emit(node.left_child(), pair, left, depth + 1, uncut_depth + 1, block);
    return written + emit(node.right_child(), pair + 1, right, depth + 1, uncut_depth + 1, block);
  }

  /// The cuts above node `index` of the input, the first at `slot`: moves `slot` to where the
  /// node itself goes and cuts `region` and deepens `depth` accordingly. Returns the nodes
  /// written.
  std::uint32_t add_cuts(std::uint32_t index, std::uint32_t uncut_depth, std::uint32_t& slot,
                         BBox& region, std::uint32_t& depth, Block& block) {
    if (facts_[index].height == NodeFacts::kUnknown) {
      Subtree below;
      gather(index, uncut_depth, below);
    }
    const NodeFacts& facts = facts_[index];
    Cut cuts[6];
    const std::uint32_t count = detail::choose_cuts(region, facts.box, facts.triangles, config_,
                                                    cut_limit(facts, depth), cuts);
    for (std::uint32_t i = 0; i < count; ++i)
      slot = detail::write_cut(cuts[i], slot, block.claim_pair(slots_), out(), region);
    depth += count;
    return 2 * count;
  }

  // The children of the top levels as two parallel tasks, kept out of line for the reason
  // given at SortedBuild::build_in_parallel.
  [[gnu::noinline]] void gather_in_parallel(const BihNode& node, std::uint32_t depth,
                                            Subtree& out_left, Subtree& out_right) {
    tbb::parallel_invoke([&] { gather(node.left_child(), depth, out_left); },
                         [&] { gather(node.right_child(), depth, out_right); });
  }
  [[gnu::noinline]] std::uint32_t emit_in_parallel(const BihNode& node, std::uint32_t pair,
                                                   const BBox& left, const BBox& right,
                                                   std::uint32_t depth, std::uint32_t uncut_depth,
                                                   Block& block) {
    std::uint32_t left_nodes = 0, right_nodes = 0;
    Block right_block;
    tbb::parallel_invoke(
        [&] { left_nodes = emit(node.left_child(), pair, left, depth, uncut_depth, block); },
        [&] {
          right_nodes = emit(node.right_child(), pair + 1, right, depth, uncut_depth, right_block);
        });
    return left_nodes + right_nodes;
  }

  /// Room for the new array: every node of the input, two slots per cut, and a partly used
  /// block per parallel task.
  static std::size_t capacity_for(std::size_t nodes, std::size_t can_cut,
                                  const EmptySpaceCutConfig& config) {
    return nodes + std::size_t(2) * config.max_cuts_per_node * can_cut +
           kBlockSlots * ((std::size_t(2) << kParallelDepth) + 1);
  }

  /// Writes the new array into scratch.nodes, sized for a tree that may get cuts above
  /// `can_cut` nodes, and swaps it in.
  void emit_tree(BihTree& tree, std::size_t can_cut) {
    const std::size_t capacity = capacity_for(tree.node_count, can_cut, config_);
    assert(capacity <= BihNode::kMaxIndex);
    detail::grow_with_headroom(scratch_.nodes, capacity);
    Block block;
    tree.node_count = emit(0, 0, tree.bounds, 0, 0, block);
    tree.node_slots = slots_.load();
    std::swap(tree.nodes, scratch_.nodes);
    // The next pass writes into the array the tree had: grown now to this one's size, room to
    // spare included, rather than in the frame of that pass (refit's first rebuild after its
    // first build took 1.2 ms instead of 0.4 on the hand, for the page faults of the array
    // growing).
    if (scratch_.nodes.size() < tree.nodes.size()) scratch_.nodes.resize(tree.nodes.size());
  }

 private:
  std::uint32_t min_triangles() const { return detail::min_cut_triangles(config_); }

  /// Cuts deepen every leaf below them, and the traversal stack holds one entry per level (a
  /// ray with a NaN origin would push the empty side too), so no leaf may end up deeper than
  /// kMaxTraversalDepth.
  std::uint32_t cut_limit(const NodeFacts& facts, std::uint32_t depth) const {
    const std::uint32_t deepest = depth + facts.height;
    const std::uint32_t room = deepest < kMaxTraversalDepth ? kMaxTraversalDepth - deepest : 0;
    return std::min(config_.max_cuts_per_node, room);
  }

  BihNode* out() { return scratch_.nodes.data(); }

  std::span<const BihNode> in_;
  SlotBox slot_box_;
  std::span<NodeFacts> facts_;
  const EmptySpaceCutConfig& config_;
  EmptySpaceCutScratch& scratch_;
  std::atomic<std::uint32_t> slots_{1};
};

/// The cuts, facts gathered first.
template <class SlotBox>
void cut_tree(BihTree& tree, SlotBox slot_box, const EmptySpaceCutConfig& config,
              EmptySpaceCutScratch& scratch) {
  if (config.max_cuts_per_node == 0 || tree.prim_ids.empty()) return;
  detail::grow_with_headroom(scratch.facts, tree.node_slots);
  CutPass<SlotBox> pass(tree, slot_box, scratch.facts, config, scratch);
  typename CutPass<SlotBox>::Subtree root;
  pass.gather(0, 0, root);
  // Cuts do not count: a tree cut before has as many nodes without them.
  tree.node_count = root.nodes;
  pass.emit_tree(tree, root.can_cut);
}

}  // namespace

void add_empty_space_cuts(BihTree& tree, std::span<const TriangleVertices> slot_triangles,
                          const EmptySpaceCutConfig& config, EmptySpaceCutScratch& scratch) {
  cut_tree(tree, TriangleBox{slot_triangles}, config, scratch);
}

void add_empty_space_cuts(BihTree& tree, std::span<const TriangleVertices> slot_triangles,
                          BihBuildScratch& build, const EmptySpaceCutConfig& config,
                          EmptySpaceCutScratch& scratch) {
  if (config.max_cuts_per_node == 0 || tree.prim_ids.empty()) return;
  // Room for the nodes a partitioning build left without facts, which are gathered here.
  detail::grow_with_headroom(build.node_facts, tree.node_slots);
  CutPass pass(tree, TriangleBox{slot_triangles}, build.node_facts, config, scratch);
  // Without the bottom-up pass, which counts them, every inner node and every leaf of at least
  // min_triangles may get cuts.
  const std::size_t leaves = (tree.node_count + 1) / 2;
  const std::size_t large_leaves = tree.prim_ids.size() / detail::min_cut_triangles(config);
  pass.emit_tree(tree, tree.node_count - leaves + std::min(leaves, large_leaves));
}

void add_empty_space_cuts(BihTree& tree, std::span<const PrimRef> refs,
                          const EmptySpaceCutConfig& config, EmptySpaceCutScratch& scratch) {
  scratch.prim_boxes.resize(refs.size());
  for (const PrimRef& ref : refs) scratch.prim_boxes[ref.prim] = {ref.lo, ref.hi};
  const std::span<const BBox> boxes = scratch.prim_boxes;
  const std::span<const std::uint32_t> ids = tree.prim_ids;
  cut_tree(
      tree, [boxes, ids](std::uint32_t slot) { return boxes[ids[slot]]; }, config, scratch);
}

}  // namespace bihrt
