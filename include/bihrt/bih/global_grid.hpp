// GlobalGrid: the global heuristic's split planes as bits of one key per triangle.
//
// The global heuristic (Wächter & Keller 2006, sec. 2.1) halves a candidate box, starting at
// the scene's box, on its longest axis; a half left empty shrinks the box instead of making a
// node. Whether a step splits or shrinks, it halves the longest axis, so the sequence of axes
// depends only on the scene box's shape. Each step is therefore one bit: which half of its
// candidate box a triangle's centre lies in. Concatenated in step order, these bits form a key
// (a Morton code whose axis interleaving follows the heuristic), and:
// - a node's triangles share the bits of all earlier steps;
// - its split is the first step on which they differ (earlier ones were shrinks);
// - sorting by key lays out every node's triangles as one contiguous range.
// The eager builder sorts the keys and finds each split by binary search; the lazy tree
// partitions by the same bits when a ray arrives; both make the same tree. Below the grid's
// finest cell (keys all equal) the builders split at the middle of the triangles' centres.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/prim_ref.hpp"

namespace bihrt {

class GlobalGrid {
 public:
  /// Key bits: halving steps followed. Every axis is halved at most kMaxBitsPerAxis times.
  static constexpr int kMaxSteps = 30;
  static constexpr int kMaxBitsPerAxis = 12;

  /// The grid of the scene box `bounds`.
  explicit GlobalGrid(const BBox& bounds);
  GlobalGrid() = default;

  /// The key of a triangle box's centre.
  std::uint32_t key(const PrimRef& ref) const { return key_of_center2(ref.center2()); }
  /// The key of a point given in doubled coordinates (PrimRef::center2). Inline and without
  /// branches: every triangle of every frame passes through here.
  std::uint32_t key_of_center2(const Vec3& center2) const {
    const auto axis_bits = [&](int a, float coordinate) {
      // Clamped in float: the centre of a box on the far face falls just past the last cell.
      // The argument order sends NaN to cell 0 (std::max returns its first argument unless
      // the second is greater): a mesh beyond +-1.7e38 has infinite doubled coordinates, and
      // inf - inf is NaN (md2_fuzzer). Any cell gives a correct tree, planes come from boxes.
      const float cell = (coordinate - bounds2_.min[a]) * cells_per_unit_[a];
      return key_bits_[a][std::uint32_t(std::min(last_cell_[a], std::max(0.0f, cell)))];
    };
    return axis_bits(0, center2.x) | axis_bits(1, center2.y) | axis_bits(2, center2.z);
  }
  /// Bits a key may have set: one per halving step, so keys are below 2^key_bits().
  int key_bits() const { return steps_; }
  /// Axis halved by the step whose bit is `bit` (0 = least significant = last step).
  int axis_of_bit(int bit) const { return axis_of_bit_[bit]; }

 private:
  BBox bounds2_;  // the scene box in doubled coordinates (PrimRef::center2)
  std::array<float, 3> cells_per_unit_{};  // cells per doubled unit along each axis
  std::array<std::uint32_t, 3> cells_{};   // cells along each axis, 2^bits
  std::array<float, 3> last_cell_{};       // cells_ - 1, as a float
  std::array<std::int8_t, 32> axis_of_bit_{};
  int steps_ = 0;
  std::array<std::vector<std::uint32_t>, 3> key_bits_;  // cell index -> its bits in the key
};

/// The bounds of the refs' boxes, computed in parallel.
BBox bounds_of(std::span<const PrimRef> refs);

/// Sets every ref's key for `grid`, in parallel.
void assign_keys(std::span<PrimRef> refs, const GlobalGrid& grid);

}  // namespace bihrt
