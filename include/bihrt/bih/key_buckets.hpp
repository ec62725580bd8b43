// KeyBuckets: the top of a lazy tree without partitions.
//
// Under the global heuristic a node's triangles are those whose keys share a prefix of bits
// (global_grid.hpp), so the nodes that split on one of the B bits below the root's split are
// unions of aligned blocks of 2^B buckets, a bucket being the triangles with one value of those
// bits. One counting pass (the first digit of a most-significant-digit radix sort) lays the
// refs out by bucket; the summary of every aligned block of buckets (box, key OR and AND) is
// gathered once, bottom-up. Then splitting such a node is a lookup: its children are two
// blocks, their ranges and planes read from the table, where partitioning read and wrote all
// of the node's refs. Only nodes within one bucket are left to partition, on demand.
//
// The tree is the one partitioning makes, node for node: the same triangles in every node, so
// the same planes (min and max are exact in any order); only the order within leaves differs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/bih/prim_ref.hpp"

namespace bihrt {

class KeyBuckets {
 public:
  /// Lays the refs of `root` (the root task over all of `refs`) out into `out`, of the same size,
  /// by bucket, and gathers the blocks' summaries, in parallel. Returns false, laying nothing
  /// out, where buckets would not pay (few refs) or cannot split (the keys are all equal);
  /// splits() then says no to every task.
  bool lay_out(std::span<const PrimRef> refs, const NodeTask& root, std::span<PrimRef> out);
  /// Forgets the layout: splits() says no until the next lay_out().
  void clear() { bits_ = 0; }

  /// Whether `task`, a node of the laid-out tree that is not a leaf, splits on one of the
  /// buckets' bits, so that split() can make it.
  bool splits(const NodeTask& task) const {
    const std::uint32_t differing = task.key_or ^ task.key_and;
    return bits_ > 0 && differing != 0 && split_bit(differing) >= lowest_bit_;
  }
  /// The global heuristic's split of `task` (splits(task) must hold), read from the table.
  NodeSplit split(const NodeTask& task, const GlobalGrid& grid) const;

  /// Key bits the buckets stand for (0 when not laid out).
  int bits() const { return bits_; }
  std::size_t memory_bytes() const {
    return (begins_.size() + cursors_.size()) * sizeof(std::uint32_t) +
           summaries_.size() * sizeof(RefsSummary);
  }

 private:
  std::uint32_t bucket_of(std::uint32_t key) const {
    return (key >> lowest_bit_) & ((1u << bits_) - 1);
  }
  /// Blocks of 2^level buckets are stored after those of every lower level.
  std::size_t block_slot(int level, std::uint32_t block) const {
    return ((std::size_t(2) << bits_) - (std::size_t(2) << (bits_ - level))) + block;
  }
  void gather_summaries(std::span<const PrimRef> out);

  int bits_ = 0;
  int lowest_bit_ = 0;
  /// Where each bucket's refs start in the layout, and the end last (2^bits + 1 entries).
  std::vector<std::uint32_t> begins_;
  /// Each chunk's write position in each bucket, chunk by chunk (the chunks are fixed parts
  /// of the input, so the layout does not depend on the threads).
  std::vector<std::uint32_t> cursors_;
  /// Every aligned block's summary, level by level from single buckets (block_slot()).
  std::vector<RefsSummary> summaries_;
};

}  // namespace bihrt
