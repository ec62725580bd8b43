// Scratch arrays that each frame's pass sizes to its tree grow with room to spare. A tree that
// gains empty-space cuts needs a little more of them on the next pass (its node count then
// counts the cuts), and grown by just that much, the new storage was page-faulted in the frame
// that needed it: refit's first re-cut took 1.1 ms on the hand at 200x200, the later ones 0.05.
#pragma once

#include <cstddef>
#include <vector>

namespace bihrt::detail {

/// Makes `v` hold at least `size` elements; half as many again when it has to grow, so that
/// the passes after it, which need a little more, find them.
template <class T>
void grow_with_headroom(std::vector<T>& v, std::size_t size) {
  if (v.size() < size) v.resize(size + size / 2);
}

}  // namespace bihrt::detail
