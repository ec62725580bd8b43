// VertexBounds: where each vertex is at one end of the interval a keyframe-pair tree serves.
//
// A pair tree is built from its interval's two ends and is valid at every time between, since
// each vertex moves linearly. At a keyframe the ends are the keyframe's positions themselves. At
// the end of a sub-interval (sub_intervals.hpp) they are positions blended to that time, which
// rounding puts a little off the exact line the traced vertices follow: there each vertex is
// bounded by a box around its blend, lo and hi, instead of one point.
#pragma once

#include <span>

#include "bihrt/animation.hpp"
#include "bihrt/bbox.hpp"

namespace bihrt {

struct VertexBounds {
  std::span<const Vec3> lo, hi;  ///< indexed as the mesh's vertices; the same span at a keyframe

  /// The ends at a keyframe: each vertex exactly where the keyframe puts it.
  static VertexBounds exact(std::span<const Vec3> positions) { return {positions, positions}; }

  /// The box of triangle `f`'s vertices at this end.
  BBox triangle_box(const Face& f) const {
    BBox box;
    for (const std::uint32_t v : f) box.extend(lo[v]).extend(hi[v]);
    return box;
  }
};

}  // namespace bihrt
