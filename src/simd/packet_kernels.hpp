// The packet kernels of each instruction set, as the dispatcher (batch_trace.cpp) sees them:
// declarations only. Their definitions (packet_traversal.hpp) are compiled, and explicitly
// instantiated for every traced tree, in the ISA's own translation unit (packet_avx2.cpp,
// packet_avx512.cpp), the only code built for that ISA.
#pragma once

#include <cstdint>
#include <span>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/keyframe_planes.hpp"
#include "bihrt/bih/lazy_bih.hpp"
#include "bihrt/bih/triangle_leaf.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/simd/isa.hpp"
#include "bihrt/still_part.hpp"
#include "ray_fields.hpp"

/// The (node source, leaf triangles) pairs that the strategies trace in batches: eager and
/// refit, lazy, and the precomputed keyframe-pair trees.
#define BIHRT_FOR_EACH_TRACED_TREE(X) \
  X(BihTree, GatheredTriangles)       \
  X(LazyBih, GatheredTriangles)       \
  X(BlendedPlaneNodes, BlendedTriangles)

namespace bihrt::simd {

struct Lanes8;   // AVX2, lanes_avx2.hpp
struct Lanes16;  // AVX-512, lanes_avx512.hpp

/// The lane type of an instruction set's kernels.
template <Isa>
struct LanesOf;
template <>
struct LanesOf<Isa::kAvx2> {
  using type = Lanes8;
};
template <>
struct LanesOf<Isa::kAvx512> {
  using type = Lanes16;
};

template <class L, class Nodes, class Triangles>
void intersect_packets(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                       std::span<const Ray> rays, std::span<Hit> hits);

template <class L, class Nodes, class Triangles>
void intersect_packets(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                       const Triangles& triangles, std::span<const Ray> rays, std::span<Hit> hits);

template <class L, class Nodes, class Triangles>
void occluded_packets(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                      std::span<const Ray> rays, std::span<std::uint8_t> occluded);

template <class L, class Nodes, class Triangles>
void occluded_packets(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                      const Triangles& triangles, std::span<const Ray> rays,
                      std::span<std::uint8_t> occluded);

template <class L>
void ray_fields(std::span<const Ray> rays, const std::uint32_t* index, int count,
                float* const (&fields)[kRayFields]);

}  // namespace bihrt::simd

/// Explicit instantiations of the kernels for lane type L and one traced tree; an ISA's
/// translation unit applies it to BIHRT_FOR_EACH_TRACED_TREE.
#define BIHRT_INSTANTIATE_PACKET_KERNELS_FOR(L, Nodes, Triangles)                                  \
  template void intersect_packets<L, Nodes, Triangles>(                                            \
      const Nodes&, const BBox&, const Triangles&, std::span<const Ray>, std::span<Hit>);          \
  template void intersect_packets<L, Nodes, Triangles>(const StillPart&, const Nodes&,             \
                                                       const BBox&, const Triangles&,              \
                                                       std::span<const Ray>, std::span<Hit>);      \
  template void occluded_packets<L, Nodes, Triangles>(                                             \
      const Nodes&, const BBox&, const Triangles&, std::span<const Ray>, std::span<std::uint8_t>); \
  template void occluded_packets<L, Nodes, Triangles>(const StillPart&, const Nodes&, const BBox&, \
                                                      const Triangles&, std::span<const Ray>,      \
                                                      std::span<std::uint8_t>);
