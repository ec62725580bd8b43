// intersect_triangles and occluded_triangles (triangle_leaf.hpp) for a batch of rays, on the
// path that active_isa() (simd/isa.hpp) selects: packets of 16 (AVX-512) or 8 (AVX2) rays
// that walk the tree together where the rays are coherent, single rays where they are not,
// and the scalar loop on the scalar path. Every path returns the scalar path's answers, bit
// for bit.
//
// The node sources and leaf policies a strategy may pass are the ones it traces with: BihTree
// and LazyBih with GatheredTriangles, BlendedPlaneNodes with BlendedTriangles.
//
// With a StillPart, each packet traces the still tree first and then the given one, as one
// scene: the hits name the whole mesh's triangles (the given tree's through
// StillPart::moving_names), and are the ones a single tree over the whole mesh would give.
#pragma once

#include <cstdint>
#include <span>

#include "bihrt/bbox.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/still_part.hpp"

namespace bihrt {

template <class Nodes, class Triangles>
void intersect_triangles_batch(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                               std::span<const Ray> rays, std::span<Hit> hits);

template <class Nodes, class Triangles>
void intersect_triangles_batch(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                               const Triangles& triangles, std::span<const Ray> rays,
                               std::span<Hit> hits);

template <class Nodes, class Triangles>
void occluded_triangles_batch(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                              std::span<const Ray> rays, std::span<std::uint8_t> occluded);

template <class Nodes, class Triangles>
void occluded_triangles_batch(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                              const Triangles& triangles, std::span<const Ray> rays,
                              std::span<std::uint8_t> occluded);

}  // namespace bihrt
