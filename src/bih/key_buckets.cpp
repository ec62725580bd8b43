#include "bihrt/bih/key_buckets.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <algorithm>
#include <bit>
#include <cassert>
#include <utility>

#include "node_partition.hpp"

namespace bihrt {

namespace {

/// Below this many refs a layout would be mostly its fixed costs. Low, so that small meshes
/// (most of the tests', and the OBJ fuzzer's) take the path that large ones take.
constexpr std::size_t kMinRefs = 16;
/// At most 2^12 buckets: each chunk's counters (16 KiB) stay in L1 while it counts or writes.
constexpr int kMaxBits = 12;
/// Buckets are made for about 2^3 refs each, were the refs spread evenly: a mesh's surface
/// leaves most of them empty, and the rest hold dozens (on Ben, a quarter hold 60 on average).
/// 2^4 or 2^5 measured level on Ben and the fairy, a little slower on the hand and the doll.
constexpr int kLog2RefsPerBucket = 3;
/// The input is cut into this many fixed chunks, each counted and written by one task.
constexpr std::size_t kChunks = 4;

}  // namespace

bool KeyBuckets::lay_out(std::span<const PrimRef> refs, const NodeTask& root,
                         std::span<PrimRef> out) {
  assert(out.size() == refs.size() && root.begin == 0 && root.end == refs.size());
  clear();
  const std::uint32_t differing = root.key_or ^ root.key_and;
  if (refs.size() < kMinRefs || differing == 0) return false;
  const int root_bit = split_bit(differing);
  const int wanted = int(std::bit_width(refs.size())) - kLog2RefsPerBucket;
  bits_ = std::clamp(wanted, 1, std::min(kMaxBits, root_bit + 1));
  lowest_bit_ = root_bit + 1 - bits_;
  const std::uint32_t buckets = 1u << bits_;

  // Each chunk counts its refs per bucket; every chunk then writes its refs of a bucket after
  // those of the chunks before it, so each bucket holds its refs in input order.
  cursors_.assign(kChunks * buckets, 0);
  const std::size_t chunk_size = (refs.size() + kChunks - 1) / kChunks;
  const auto chunk_refs = [&](std::size_t chunk) {
    const std::size_t begin = std::min(refs.size(), chunk * chunk_size);
    return refs.subspan(begin, std::min(refs.size(), begin + chunk_size) - begin);
  };
  const auto for_each_chunk = [&](auto&& work) {
    tbb::parallel_for(std::size_t(0), kChunks, [&](std::size_t chunk) {
      work(chunk_refs(chunk), std::span(cursors_).subspan(chunk * buckets, buckets));
    });
  };
  for_each_chunk([&](std::span<const PrimRef> part, std::span<std::uint32_t> counts) {
    for (const PrimRef& r : part) ++counts[bucket_of(r.key)];
  });
  begins_.resize(buckets + 1);
  std::uint32_t position = 0;
  for (std::uint32_t bucket = 0; bucket < buckets; ++bucket) {
    begins_[bucket] = position;
    for (std::size_t chunk = 0; chunk < kChunks; ++chunk)
      position += std::exchange(cursors_[chunk * buckets + bucket], position);
  }
  begins_[buckets] = position;
  for_each_chunk([&](std::span<const PrimRef> part, std::span<std::uint32_t> cursors) {
    for (const PrimRef& r : part) out[cursors[bucket_of(r.key)]++] = r;
  });
  gather_summaries(out);
  return true;
}

void KeyBuckets::gather_summaries(std::span<const PrimRef> out) {
  const std::uint32_t buckets = 1u << bits_;
  summaries_.resize((std::size_t(2) << bits_) - 1);
  tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, buckets, 64), [&](const auto& range) {
    for (std::uint32_t bucket = range.begin(); bucket < range.end(); ++bucket) {
      detail::SideFacts facts;
      for (std::uint32_t i = begins_[bucket]; i < begins_[bucket + 1]; ++i) facts.add(out[i]);
      summaries_[bucket] = facts.summary();
    }
  });
  for (int level = 1; level <= bits_; ++level) {
    for (std::uint32_t block = 0; block < (buckets >> level); ++block) {
      RefsSummary merged = summaries_[block_slot(level - 1, 2 * block)];
      summaries_[block_slot(level, block)] =
          merged.merge(summaries_[block_slot(level - 1, 2 * block + 1)]);
    }
  }
}

NodeSplit KeyBuckets::split(const NodeTask& task, const GlobalGrid& grid) const {
  assert(splits(task));
  const int bit = split_bit(task.key_or ^ task.key_and);
  // The children are the two blocks of 2^level buckets that make up the task's block: the
  // task's keys share every bit above `bit`, and key_and has `bit` clear.
  const int level = bit - lowest_bit_;
  const std::uint32_t left = bucket_of(task.key_and) >> level;
  const std::uint32_t middle = begins_[(left + 1) << level];
  assert(left % 2 == 0 && begins_[left << level] == task.begin &&
         begins_[(left + 2) << level] == task.end);
  return detail::split_at(task, grid.axis_of_bit(bit), middle, summaries_[block_slot(level, left)],
                          summaries_[block_slot(level, left + 1)]);
}

}  // namespace bihrt
