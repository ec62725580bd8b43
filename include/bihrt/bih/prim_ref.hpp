// PrimRef: what a BIH builder sees of a triangle, its bounding box and its index.
//
// Builders never see a mesh: they partition an array of these in place. The eager and lazy
// strategies fill it from the blended triangles of a frame, the precomputed strategy from the
// union of each triangle's boxes at the two ends of a pair tree's interval.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bbox.hpp"
#include "bihrt/bih/vertex_bounds.hpp"

namespace bihrt {

struct PrimRef {
  Vec3 lo;
  std::uint32_t prim;
  Vec3 hi;
  /// The global heuristic key of the centre (global_grid.hpp), set by the builders.
  std::uint32_t key = 0;

  /// Twice the box centre along an axis: the quantity partitions compare. Doubling avoids a
  /// multiply and is exact, so every comparison of one ref agrees with every other.
  float center2(int axis) const { return lo[axis] + hi[axis]; }
  Vec3 center2() const { return lo + hi; }
};
// 32 bytes: two refs per cache line, and a partition swaps them as whole aligned blocks.
static_assert(sizeof(PrimRef) == 32);

/// The ref of one triangle over `positions`, its key not yet set.
inline PrimRef triangle_ref(const Face& f, std::span<const Vec3> positions, std::uint32_t prim) {
  const BBox box = BBox::of_point(positions[f[0]]).extend(positions[f[1]]).extend(positions[f[2]]);
  return {box.min, prim, box.max};
}

/// Refs of the triangles `faces` over `positions`, computed in parallel into `out`.
void make_prim_refs(std::span<const Face> faces, std::span<const Vec3> positions,
                    std::vector<PrimRef>& out);

/// Refs of the union of each triangle's boxes at the two ends of a pair tree's interval (two
/// keyframes, or a sub-interval's ends), padded so that the triangle blended to any time
/// between, rounding included, lies inside.
void make_union_prim_refs(std::span<const Face> faces, const VertexBounds& start,
                          const VertexBounds& end, std::vector<PrimRef>& out);

}  // namespace bihrt
