// Sorting triangles by their global-heuristic keys (global_grid.hpp), the one sort of an eager
// build. A triangle travels through the sort as one 64-bit item, its key in the high half and
// its index in the low half, so that a radix pass moves 8 bytes per triangle instead of a
// 32-byte PrimRef.
#pragma once

#include <cstdint>
#include <vector>

namespace bihrt::detail {

inline std::uint64_t keyed_index(std::uint32_t key, std::uint32_t index) {
  return (std::uint64_t(key) << 32) | index;
}
inline std::uint32_t key_of(std::uint64_t item) {
  return std::uint32_t(item >> 32);
}
inline std::uint32_t index_of(std::uint64_t item) {
  return std::uint32_t(item);
}

/// Sorts `items` by key, stably (equal keys keep their order), for keys below 2^key_bits: an
/// LSD radix sort in as few digits of at most 10 bits as the keys need. The digit counts of
/// every pass come from one read of the items; `scratch` is reused storage. Serial: splitting
/// the passes over two cores measured slower here (the scatter is bound by memory, and each
/// pass would pay two fork-joins).
void sort_by_key(std::vector<std::uint64_t>& items, std::vector<std::uint64_t>& scratch,
                 int key_bits);

}  // namespace bihrt::detail
