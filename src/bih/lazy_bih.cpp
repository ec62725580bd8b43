#include "bihrt/bih/lazy_bih.hpp"

#include <tbb/parallel_invoke.h>
#include <cassert>
#include <thread>

#include "cut_choice.hpp"
#include "node_partition.hpp"

namespace bihrt {

namespace {

/// Slots for the cuts of a tree over n triangles: every inner node (at most n - 1) and every
/// leaf big enough to be cut (at most n / min_cut_triangles) may get config.max_cuts_per_node
/// of them, two slots each.
std::size_t max_cut_slots(std::size_t n, const EmptySpaceCutConfig& config) {
  return std::size_t(2) * config.max_cuts_per_node * (n + n / detail::min_cut_triangles(config));
}

/// Cut slots a thread claims at once. A claim that no longer fits in a thread's block leaves
/// the rest unused (fewer than 2 * 6 slots), so blocks waste at most 1/21 of the slots, plus
/// the part each thread leaves of its last block.
constexpr std::uint32_t kCutBlockSlots = 256;
/// Slots beyond max_cut_slots() for what the blocks leave unused, with up to this many
/// threads. Past them a node goes uncut (still a valid tree, not quite eager's).
constexpr std::size_t kCutBlocksOfSpare = 64;
std::size_t cut_slot_capacity(std::size_t n, const EmptySpaceCutConfig& config) {
  const std::size_t slots = max_cut_slots(n, config);
  return slots == 0 ? 0 : slots + slots / 16 + kCutBlocksOfSpare * kCutBlockSlots;
}

}  // namespace

void LazyBih::reset(std::span<PrimRef> refs, const RefsSummary& summary, const BBox& bounds,
                    const GlobalGrid& grid, const BihConfig& config, LazyLeafFill leaf_fill) {
  config_ = config;
  leaf_fill_ = leaf_fill;
  // The nodes proper: the root at 0, and each inner node's children at twice the position of
  // its split in the refs (build_node), from 2 to 2n - 1.
  const std::size_t node_slots = std::max<std::size_t>(1, 2 * refs.size());
  const std::size_t capacity = node_slots + cut_slot_capacity(refs.size(), config.cuts);
  assert(capacity <= BihNode::kMaxIndex);
  if (state_capacity_ < capacity) {
    states_ = std::make_unique<std::atomic<std::uint8_t>[]>(capacity);
    state_capacity_ = capacity;
  }
  nodes_.resize(capacity);
  tasks_.resize(node_slots);
  first_cut_slot_ = std::uint32_t(node_slots);
  prim_ids_.resize(refs.size());
  bounds_ = bounds;
  // The refs come with their keys, as with their boxes; beyond the buckets' top bits, sorting
  // waits for the rays.
  grid_ = grid;
  tasks_[0] = root_task(std::uint32_t(refs.size()), summary, bounds_);
  refs_ = refs;
  buckets_.clear();
  if (config.heuristic == SplitHeuristic::kGlobal) {
    laid_out_refs_.resize(refs.size());
    if (buckets_.lay_out(refs, tasks_[0], laid_out_refs_)) refs_ = laid_out_refs_;
  }
  states_[0].store(kUnbuilt, std::memory_order_relaxed);
  inner_tally_.clear();
  leaf_tally_.clear();
  cut_slots_.store(first_cut_slot_, std::memory_order_relaxed);
  cut_blocks_.for_each([](auto& block) { block.store(0, std::memory_order_relaxed); });
  if (refs.size() > config.parallel_threshold) build_top(0);
}

// Every frame's rays pass through the top of the tree, and there the first ray's thread would
// partition most of the array alone while the others wait for it; built here, the two halves
// of each large node are partitioned by two cores at once.
void LazyBih::build_top(std::uint32_t index) const {
  build_node(index);
  // Past the node's cuts, made with it, to the node itself.
  const BihNode& built = nodes_[detail::below_cuts(nodes_.data(), index)];
  if (built.is_leaf()) return;
  const auto build_if_large = [this](std::uint32_t child) {
    if (tasks_[child].size() > config_.parallel_threshold) build_top(child);
  };
  tbb::parallel_invoke([&] { build_if_large(built.left_child()); },
                       [&] { build_if_large(built.right_child()); });
}

void LazyBih::build_node(std::uint32_t index) const {
  std::atomic<std::uint8_t>& state = states_[index];
  std::uint8_t expected = kUnbuilt;
  if (!state.compare_exchange_strong(expected, kBuilding, std::memory_order_acquire)) {
    // Another thread is building this node: its partition takes microseconds, so wait.
    while (state.load(std::memory_order_acquire) != kBuilt) std::this_thread::yield();
    return;
  }
  assert(index < first_cut_slot_ && "a cut's slots are built with the node below it");
  BuildTally tally;
  build_task(index, tasks_[index], tally);
  if (tally.inner > 0) inner_tally_.add(tally.inner);
  if (tally.leaves > 0) leaf_tally_.add((tally.leaves << 32) | tally.prims);
  state.store(kBuilt, std::memory_order_release);
}

namespace {

/// At most this many triangles, a node's whole subtree is built with it: a reached node this
/// small has most of its leaves reached too, and built in one go its nodes skip what each lazy
/// node pays (a locked exchange, a task written and read back, a tally). With leaves of up to
/// 4 triangles, 8 (a node and its leaves, mostly) measured 1-4% faster than none on every
/// built-in, 24 or more slower on Ben at 200x200 (nodes no ray reaches, built). Under the
/// packet paths' leaves of 16 (default_max_leaf_size()) such nodes are leaves already, and 32
/// or 64 measured level on the doll and the hand, 2-6% slower on Ben: it serves small
/// --leaf-size values.
constexpr std::uint32_t kWholeSubtreeSize = 8;

}  // namespace

void LazyBih::build_task(std::uint32_t index, NodeTask task, BuildTally& tally) const {
  // The cuts first, at `index`, narrowing the region the node and its children see, as the
  // eager step's top-down pass does; the node goes where the chain ends.
  std::uint32_t slot = index;
  detail::Cut cuts[6];
  const std::uint32_t cut_count = detail::choose_cuts(task.region, task.box, task.size(),
                                                      config_.cuts, cut_limit(task.depth), cuts);
  std::uint32_t pair = cut_count > 0 ? claim_cut_slots(2 * cut_count) : kNoCutSlots;
  if (pair != kNoCutSlots) {
    for (std::uint32_t i = 0; i < cut_count; ++i, pair += 2) {
      states_[pair].store(kBuilt, std::memory_order_relaxed);
      states_[pair + 1].store(kBuilt, std::memory_order_relaxed);
      slot = detail::write_cut(cuts[i], slot, pair, nodes_.data(), task.region);
    }
    task.depth += cut_count;
    tally.inner += cut_count;
    tally.leaves += cut_count;
  }
  const NodeSplit split = this->split(task);
  if (split.is_leaf) {
    for (std::uint32_t i = task.begin; i < task.end; ++i) prim_ids_[i] = refs_[i].prim;
    if (leaf_fill_.function)
      leaf_fill_.function(leaf_fill_.context, prim_ids_, task.begin, task.size());
    nodes_[slot] = BihNode::leaf(task.begin, task.size());
    ++tally.leaves;
    tally.prims += task.size();
    return;
  }
  // The children's pair goes where the split falls in the refs: each position between two
  // refs splits at most one node, so no two nodes claim a pair (slots 2 to 2n - 1, below the
  // cuts'), and no thread need ask another where the next free pair is.
  const std::uint32_t left = 2 * split.left.end;
  assert(left + 1 < first_cut_slot_);
  ++tally.inner;
  nodes_[slot] = BihNode::inner(split.axis, left, split.clip_left, split.clip_right);
  if (task.size() <= kWholeSubtreeSize) {
    // Published with the node the build started at, whose release store comes after these.
    states_[left].store(kBuilt, std::memory_order_relaxed);
    states_[left + 1].store(kBuilt, std::memory_order_relaxed);
    build_task(left, split.left, tally);
    build_task(left + 1, split.right, tally);
    return;
  }
  tasks_[left] = split.left;
  tasks_[left + 1] = split.right;
  states_[left].store(kUnbuilt, std::memory_order_relaxed);
  states_[left + 1].store(kUnbuilt, std::memory_order_relaxed);
}

NodeSplit LazyBih::split(const NodeTask& task) const {
  if (!detail::ends_in_leaf(task, config_) && buckets_.splits(task))
    return buckets_.split(task, grid_);
  return detail::split_node_inline(refs_, task, config_, grid_);
}

// The eager step limits a node's cuts by the height of the tree below it, so that no leaf ends
// up deeper than the traversal stack; a lazy node is cut before anything below it exists.
// Instead the depth at which the lazy tree stops splitting (max_depth, within the stack) counts
// the cuts, and cuts never push a node there themselves. The two trees differ only where one
// of the limits binds: lazy's on a path that reaches max_depth with its cuts (fairy's deepest
// leaf, cuts included, is at depth 42), eager's above a subtree built by partitioning, whose
// height it takes to be as large as its size and max_depth allow (fairy at T = 3: one node of
// 174K, at depth 18, that lazy cuts and eager does not).
std::uint32_t LazyBih::cut_limit(std::uint32_t depth) const {
  const std::uint32_t room = depth + 1 < config_.max_depth ? config_.max_depth - depth - 1 : 0;
  return std::min(config_.cuts.max_cuts_per_node, room);
}

std::uint32_t LazyBih::claim_cut_slots(std::uint32_t count) const {
  std::atomic<std::uint64_t>& mine = cut_blocks_.mine();
  std::uint64_t block = mine.load(std::memory_order_relaxed);
  while (std::uint32_t(block >> 32) - std::uint32_t(block) >= count)
    if (mine.compare_exchange_weak(block, block + count, std::memory_order_relaxed))
      return std::uint32_t(block);
  const auto capacity = std::uint32_t(nodes_.size());
  std::uint32_t first = cut_slots_.load(std::memory_order_relaxed), taken = 0;
  do {
    if (capacity - first < count) return kNoCutSlots;
    taken = std::min(kCutBlockSlots, capacity - first);
  } while (!cut_slots_.compare_exchange_weak(first, first + taken, std::memory_order_relaxed));
  // The rest of the new block replaces what was left of the old one, unless a thread sharing
  // the stripe changed it meanwhile: then the rest goes unused.
  const std::uint64_t rest = (std::uint64_t(first + taken) << 32) | (first + count);
  mine.compare_exchange_strong(block, rest, std::memory_order_relaxed);
  return first;
}

void LazyBih::build_all() const {
  std::vector<std::uint32_t> pending = {0};
  while (!pending.empty()) {
    const std::uint32_t index = pending.back();
    pending.pop_back();
    const BihNode& n = node(index);
    if (!n.is_leaf()) {
      pending.push_back(n.left_child());
      pending.push_back(n.right_child());
    }
  }
}

}  // namespace bihrt
