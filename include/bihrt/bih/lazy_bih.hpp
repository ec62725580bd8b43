// LazyBih: a BIH whose nodes are built when the first ray reaches them (Wächter & Keller 2006,
// sec. 4, "construction on demand"). Triangles in parts of the tree that no ray visits are
// never sorted. Nodes split by the same global-heuristic key bits as the eager builder
// (global_grid.hpp), so every node holds the same triangles as the eager tree's.
//
// The nodes that split on the top bits of the keys are not partitioned: reset() lays the refs
// out by those bits once (key_buckets.hpp), and such a node's split is a lookup. Only nodes
// within one bucket, of a few dozen triangles, partition their refs when a ray arrives.
//
// Empty-space cuts (empty_space_cuts.hpp) are made with the node they stand above: the thread
// that builds a node knows its region (carried in its task from its parent's planes and cuts)
// and its refs' box (gathered by the parent's split), and decides its cuts by the eager
// step's own rule (cut_choice.hpp). Node `index` then holds the first cut, the chain ends at the
// node itself, and the cuts' pairs are claimed from a range of slots of their own, past the
// 2n that the nodes proper can fill, so that only those need a task. Each thread claims them in
// blocks: one counter claimed by every cut was a line both cores wrote in turn, a third of the
// node build on Ben.
//
// Each node is a small state machine on an atomic:
//
//   kUnbuilt --(CAS, by the one thread that wins it)--> kBuilding --(release store)--> kBuilt
//
// Why this is race-free with many threads tracing at once:
// - A node's task (range of refs, candidate box) is written before the node becomes reachable:
//   the root's by reset(), before any ray; a child's by the thread building its parent, before
//   the parent's release store of kBuilt. A thread only learns a child's index by reading the
//   parent after an acquire load that saw kBuilt, so it sees the child's task and kUnbuilt.
// - Only the thread that wins the kUnbuilt -> kBuilding exchange partitions the node's range.
//   Ranges of unbuilt nodes are disjoint (children split their parent's range, and ancestors are
//   finished), so no two builders ever touch the same refs.
// - The node record, its leaf ids and what LazyLeafFill copies for a leaf are written before
//   the release store and read only after an acquire load that saw kBuilt. A thread that finds
//   kBuilding waits for kBuilt.
// - A node's cuts, their empty leaves and the node itself at the chain's end are written, and
//   their slots' states set to kBuilt, by the thread that builds the node, before its release
//   store; a reader reaches them only through the node's first slot, so after that store.
// - A node of at most 8 triangles is built with its whole subtree, by the same thread, under
//   the node's one state: its descendants' states are set built before the node's release
//   store, and a reader reaches them only through the node.
// - Child pairs sit at fixed slots and cut pairs come from blocks that each thread claims with
//   compare-exchanges, in a preallocated array that never grows, so no reader sees storage
//   move.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_node.hpp"
#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/key_buckets.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/per_thread.hpp"

namespace bihrt {

/// What the thread that builds a leaf does, before it publishes the leaf, with the triangles
/// it has just placed in prim_ids()[first, first + count): lets the caller copy what its leaf
/// test reads (the triangles' vertices) into leaf order, as the eager build does, under the
/// same state machine (a reader sees the copy once it sees the leaf).
struct LazyLeafFill {
  void (*function)(void* context, std::span<const std::uint32_t> prim_ids, std::uint32_t first,
                   std::uint32_t count) = nullptr;
  void* context = nullptr;
};

class LazyBih {
 public:
  /// Starts a new tree over `refs`, whose summary is `summary` (make_keyed_prim_refs() gives
  /// both), whose box is `bounds` and whose keys are set for `grid` (the grid of `bounds`). The
  /// tree lays the refs out in storage of its own when its buckets pay, and otherwise reorders
  /// them in place as nodes are built (so they must outlive the frame). Nodes of more than
  /// config.parallel_threshold triangles are built at once, in parallel; the rest wait for the
  /// rays. Not thread-safe: call between frames.
  void reset(std::span<PrimRef> refs, const RefsSummary& summary, const BBox& bounds,
             const GlobalGrid& grid, const BihConfig& config, LazyLeafFill leaf_fill = {});

  /// Node `index`, built first if no ray has reached it yet. Thread-safe.
  const BihNode& node(std::uint32_t index) const {
    if (states_[index].load(std::memory_order_acquire) != kBuilt) build_node(index);
    return nodes_[index];
  }

  const BBox& bounds() const { return bounds_; }
  std::span<const std::uint32_t> prim_ids() const { return prim_ids_; }

  /// Builds every node no ray has reached yet, giving the full tree (for statistics).
  void build_all() const;

  /// Nodes built so far in this frame, cuts and their empty leaves included.
  std::size_t nodes_built() const { return inner_tally_.total() + (leaf_tally_.total() >> 32); }
  /// Triangles sorted into built leaves so far in this frame.
  std::size_t prims_in_leaves() const { return leaf_tally_.total() & 0xFFFFFFFFu; }
  std::size_t node_capacity() const { return nodes_.size(); }
  /// Bytes the tree holds whether or not its nodes are built: nodes, cuts and their states for
  /// the worst case, the nodes' tasks, the ids, the buckets and their layout of the refs (the
  /// refs given to reset() are the caller's).
  std::size_t memory_bytes() const {
    return nodes_.size() * sizeof(BihNode) + tasks_.size() * sizeof(NodeTask) + state_capacity_ +
           prim_ids_.size() * sizeof(std::uint32_t) + laid_out_refs_.size() * sizeof(PrimRef) +
           buckets_.memory_bytes();
  }

 private:
  enum State : std::uint8_t { kUnbuilt, kBuilding, kBuilt };

  /// What one build_node() call built, added to the tallies once. A cut counts as an inner
  /// node and its empty leaf as a leaf.
  struct BuildTally {
    std::uint64_t inner = 0, leaves = 0, prims = 0;
  };

  void build_node(std::uint32_t index) const;
  /// Builds node `index` over `task`, with its cuts, and small nodes' subtrees with them.
  void build_task(std::uint32_t index, NodeTask task, BuildTally& tally) const;
  /// What node `task` becomes: a leaf, a lookup in the buckets, or a partition of its refs.
  NodeSplit split(const NodeTask& task) const;
  void build_top(std::uint32_t index) const;
  /// Most cuts above a node `depth` levels down, cuts above it counted.
  std::uint32_t cut_limit(std::uint32_t depth) const;
  /// The first of `count` free slots for cuts, or kNoCutSlots when all are taken.
  std::uint32_t claim_cut_slots(std::uint32_t count) const;
  static constexpr std::uint32_t kNoCutSlots = ~0u;

  // Mutable: building on demand is an implementation detail of a logically const lookup.
  mutable std::vector<BihNode> nodes_;
  mutable std::vector<NodeTask> tasks_;
  mutable std::unique_ptr<std::atomic<std::uint8_t>[]> states_;
  mutable std::vector<std::uint32_t> prim_ids_;
  /// The refs the nodes partition: the caller's, or laid_out_refs_.
  std::span<PrimRef> refs_;
  std::vector<PrimRef> laid_out_refs_;
  KeyBuckets buckets_;
  BihConfig config_;
  LazyLeafFill leaf_fill_;
  GlobalGrid grid_;
  BBox bounds_;
  std::size_t state_capacity_ = 0;
  /// Where the cuts' slots start: past the most that the nodes proper can fill.
  std::uint32_t first_cut_slot_ = 0;
  // One atomic add per node built. Threads building nodes at once contend for the lines they
  // add to, which costs more than the counting: so the tallies are striped by thread, and each
  // counter has lines of its own. Last, so that the members every builder reads share no line
  // with them.
  /// Inner nodes built.
  mutable StripedTally inner_tally_;
  /// Leaves built (high 32 bits) and the triangles in them (low 32 bits).
  mutable StripedTally leaf_tally_;
  /// Each thread's block of cut slots [next, end) that it claimed and has not used yet, packed
  /// as next | end << 32 so that one compare-exchange claims from it (on a line of its own,
  /// but shared by threads beyond PerThread's stripes).
  mutable PerThread<std::atomic<std::uint64_t>> cut_blocks_;
  /// The next cut slot no block holds.
  alignas(64) mutable std::atomic<std::uint32_t> cut_slots_{0};
};

}  // namespace bihrt
