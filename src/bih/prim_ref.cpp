#include "bihrt/bih/prim_ref.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace bihrt {

namespace {

constexpr std::size_t kGrain = 4096;

BBox triangle_box(const Face& f, std::span<const Vec3> p) {
  return BBox::of_point(p[f[0]]).extend(p[f[1]]).extend(p[f[2]]);
}

PrimRef make_ref(const BBox& box, std::size_t prim) {
  return {box.min, static_cast<std::uint32_t>(prim), box.max};
}

}  // namespace

void make_prim_refs(std::span<const Face> faces, std::span<const Vec3> positions,
                    std::vector<PrimRef>& out) {
  out.resize(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      out[i] = make_ref(triangle_box(faces[i], positions), i);
  });
}

void make_union_prim_refs(std::span<const Face> faces, std::span<const Vec3> start,
                          std::span<const Vec3> end, std::vector<PrimRef>& out) {
  out.resize(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      out[i] = make_ref(triangle_box(faces[i], start).extend(triangle_box(faces[i], end)), i);
  });
}

}  // namespace bihrt
