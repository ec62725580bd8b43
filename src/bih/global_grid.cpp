#include "bihrt/bih/global_grid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <algorithm>
#include <bit>
#include <limits>

namespace bihrt {

GlobalGrid::GlobalGrid(const BBox& bounds) {
  bounds2_ = BBox{bounds.min * 2.0f, bounds.max * 2.0f};
  // Replay the heuristic's halvings on the box's extents to learn the axis of every step.
  Vec3 extent = bounds2_.extent();
  std::array<int, 3> bits = {0, 0, 0};
  std::array<std::int8_t, kMaxSteps> step_axis{};
  int steps = 0;
  while (steps < kMaxSteps) {
    const int axis = largest_axis(extent);
    if (!(extent[axis] > 0.0f) || bits[axis] == kMaxBitsPerAxis) break;
    step_axis[steps++] = std::int8_t(axis);
    extent[axis] *= 0.5f;
    ++bits[axis];
  }
  steps_ = steps;
  for (int a = 0; a < 3; ++a) {
    cells_[a] = 1u << bits[a];
    last_cell_[a] = float(cells_[a] - 1);
    const float e = bounds2_.extent()[a];
    // An extent below about 1e-35 (4096 cells over it) would make this overflow to infinity,
    // and a zero offset times infinity is NaN (gltf_fuzzer, a mesh 1e-40 thick): clamped to
    // the largest float, such a thin axis keeps every centre in its first cells. Through double
    // the quotient rounds as the float division did (53 >= 2 x 24 + 2 bits).
    cells_per_unit_[a] = e > 0.0f ? float(std::min(double(cells_[a]) / double(e),
                                                   double(std::numeric_limits<float>::max())))
                                  : 0.0f;
  }
  // Step s sets key bit (steps - 1 - s); an axis's coarsest cell bit goes to its first step.
  std::array<std::array<std::uint32_t, kMaxBitsPerAxis>, 3> key_of_cell_bit{};
  std::array<int, 3> level = {0, 0, 0};
  for (int s = 0; s < steps; ++s) {
    const int axis = step_axis[s];
    const int bit = steps - 1 - s;
    axis_of_bit_[bit] = std::int8_t(axis);
    key_of_cell_bit[axis][bits[axis] - 1 - level[axis]++] = 1u << bit;
  }
  // A cell's key bits are those of its lowest set bit and of the cell without it: one step per
  // cell, where testing every bit of every cell took twelve (paid in every frame's blend).
  for (int a = 0; a < 3; ++a) {
    key_bits_[a].resize(cells_[a]);
    key_bits_[a][0] = 0u;
    for (std::uint32_t cell = 1; cell < cells_[a]; ++cell)
      key_bits_[a][cell] =
          key_bits_[a][cell & (cell - 1)] | key_of_cell_bit[a][std::countr_zero(cell)];
  }
}

BBox bounds_of(std::span<const PrimRef> refs) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, refs.size(), 8192), BBox{},
      [&](const auto& r, BBox box) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) box.extend(refs[i].lo).extend(refs[i].hi);
        return box;
      },
      [](BBox a, const BBox& b) { return a.extend(b); });
}

void assign_keys(std::span<PrimRef> refs, const GlobalGrid& grid) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, refs.size(), 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) refs[i].key = grid.key(refs[i]);
  });
}

}  // namespace bihrt
