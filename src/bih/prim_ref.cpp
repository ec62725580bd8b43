#include "bihrt/bih/prim_ref.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <algorithm>
#include <cmath>

namespace bihrt {

namespace {

constexpr std::size_t kGrain = 4096;

PrimRef make_ref(const BBox& box, std::size_t prim) {
  return {box.min, static_cast<std::uint32_t>(prim), box.max};
}

}  // namespace

void make_prim_refs(std::span<const Face> faces, std::span<const Vec3> positions,
                    std::vector<PrimRef>& out) {
  out.resize(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      out[i] = triangle_ref(faces[i], positions, std::uint32_t(i));
  });
}

/// Grows a box by the rounding error of lerp() between points inside it. (1-t)a + tb is within
/// a few ulps of the exact blend, which lies in the box; a blended vertex an ulp outside would
/// let a ray aimed exactly at it miss the node it is in.
BBox pad_for_blending(BBox box) {
  constexpr float kRelativeError = 1.0f / (1 << 21);  // 8 ulps
  for (int a = 0; a < 3; ++a) {
    const float pad = std::max(std::fabs(box.min[a]), std::fabs(box.max[a])) * kRelativeError;
    box.min[a] -= pad;
    box.max[a] += pad;
  }
  return box;
}

void make_union_prim_refs(std::span<const Face> faces, const VertexBounds& start,
                          const VertexBounds& end, std::vector<PrimRef>& out) {
  out.resize(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const BBox both = start.triangle_box(faces[i]).extend(end.triangle_box(faces[i]));
      out[i] = make_ref(pad_for_blending(both), i);
    }
  });
}

}  // namespace bihrt
