#include "bihrt/bih/batch_trace.hpp"

#include <cassert>

#include "bihrt/simd/isa.hpp"
#include "isa_dispatch.hpp"
#include "packet_kernels.hpp"

namespace bihrt {

namespace {

// Calls packets.template operator()<L>() with the lane type of the active path, or scalar() on
// the scalar path (and on paths this build has no kernels for, which set_active_isa refuses).
template <class Packets, class Scalar>
void on_active_path(Packets&& packets, Scalar&& scalar) {
  detail::on_active_isa([&]<Isa kIsa>() {
    if constexpr (kIsa == Isa::kScalar)
      scalar();
    else
      packets.template operator()<typename simd::LanesOf<kIsa>::type>();
  });
}

}  // namespace

template <class Nodes, class Triangles>
void intersect_triangles_batch(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                               std::span<const Ray> rays, std::span<Hit> hits) {
  assert(rays.size() == hits.size());
  on_active_path(
      [&]<class L>() { simd::intersect_packets<L>(nodes, bounds, triangles, rays, hits); },
      [&] {
        for (std::size_t i = 0; i < rays.size(); ++i)
          hits[i] = intersect_triangles(nodes, bounds, triangles, rays[i]);
      });
}

template <class Nodes, class Triangles>
void intersect_triangles_batch(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                               const Triangles& triangles, std::span<const Ray> rays,
                               std::span<Hit> hits) {
  assert(rays.size() == hits.size());
  on_active_path(
      [&]<class L>() { simd::intersect_packets<L>(still, nodes, bounds, triangles, rays, hits); },
      [&] {
        for (std::size_t i = 0; i < rays.size(); ++i)
          hits[i] = intersect_after_still(still, nodes, bounds, triangles, rays[i]);
      });
}

template <class Nodes, class Triangles>
void occluded_triangles_batch(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                              std::span<const Ray> rays, std::span<std::uint8_t> occluded) {
  assert(rays.size() == occluded.size());
  on_active_path(
      [&]<class L>() { simd::occluded_packets<L>(nodes, bounds, triangles, rays, occluded); },
      [&] {
        for (std::size_t i = 0; i < rays.size(); ++i)
          occluded[i] = occluded_triangles(nodes, bounds, triangles, rays[i]) ? 1 : 0;
      });
}

template <class Nodes, class Triangles>
void occluded_triangles_batch(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                              const Triangles& triangles, std::span<const Ray> rays,
                              std::span<std::uint8_t> occluded) {
  assert(rays.size() == occluded.size());
  on_active_path(
      [&]<class L>() {
        simd::occluded_packets<L>(still, nodes, bounds, triangles, rays, occluded);
      },
      [&] {
        for (std::size_t i = 0; i < rays.size(); ++i)
          occluded[i] = occluded_after_still(still, nodes, bounds, triangles, rays[i]) ? 1 : 0;
      });
}

namespace simd {

void ray_fields(std::span<const Ray> rays, const std::uint32_t* index, int count,
                float* const (&fields)[kRayFields]) {
  assert(count >= 0 && count <= kMaxRayFieldLanes);
  on_active_path([&]<class L>() { simd::ray_fields<L>(rays, index, count, fields); },
                 [&] {
                   for (int lane = 0; lane < count; ++lane) {
                     const Ray& ray = rays[index[lane]];
                     const float values[kRayFields] = {
                         ray.origin.x,    ray.origin.y,    ray.origin.z, ray.direction.x,
                         ray.direction.y, ray.direction.z, ray.tmin,     ray.tmax};
                     for (int f = 0; f < kRayFields; ++f) fields[f][lane] = values[f];
                   }
                 });
}

}  // namespace simd

#define BIHRT_INSTANTIATE_BATCH_TRACE(Nodes, Triangles)                                            \
  template void intersect_triangles_batch(const Nodes&, const BBox&, const Triangles&,             \
                                          std::span<const Ray>, std::span<Hit>);                   \
  template void intersect_triangles_batch(const StillPart&, const Nodes&, const BBox&,             \
                                          const Triangles&, std::span<const Ray>, std::span<Hit>); \
  template void occluded_triangles_batch(const Nodes&, const BBox&, const Triangles&,              \
                                         std::span<const Ray>, std::span<std::uint8_t>);           \
  template void occluded_triangles_batch(const StillPart&, const Nodes&, const BBox&,              \
                                         const Triangles&, std::span<const Ray>,                   \
                                         std::span<std::uint8_t>);
BIHRT_FOR_EACH_TRACED_TREE(BIHRT_INSTANTIATE_BATCH_TRACE)

}  // namespace bihrt
