// Leaf callbacks that intersect triangles, and the two queries built from them.
//
// Where a leaf's triangles come from is a policy: a frame's blended positions (eager, lazy), or
// two keyframes blended to the ray's own time (precomputed). Both blend through lerp() in
// vec3.hpp, so a precomputed tree at local time t tests bit for bit the triangles that an eager
// tree built at t tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/next_float.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/watertight.hpp"

namespace bihrt {

/// One triangle of a leaf: its index in the mesh and its three vertices.
struct LeafTriangle {
  std::uint32_t prim;
  Vec3 a, b, c;
};

/// The three vertices of a triangle, stored together.
struct TriangleVertices {
  Vec3 a, b, c;
};

// Leaf policies: where the triangle in slot i of the tree's id array comes from.

/// A frame's triangles copied in leaf order by the build (eager, frame_build.hpp) or as each
/// leaf is built (lazy): one contiguous read per triangle instead of an id, a face and three
/// scattered vertices.
struct GatheredTriangles {
  std::span<const std::uint32_t> prim_ids;
  std::span<const TriangleVertices> vertices;  ///< in slot order
  LeafTriangle operator()(std::uint32_t slot) const {
    const TriangleVertices& v = vertices[slot];
    return {prim_ids[slot], v.a, v.b, v.c};
  }
};

/// Two keyframes blended to local time t on demand (precomputed keyframe-pair trees).
struct BlendedTriangles {
  std::span<const std::uint32_t> prim_ids;
  std::span<const Face> faces;
  std::span<const Vec3> start, end;
  float t;
  LeafTriangle operator()(std::uint32_t slot) const {
    const std::uint32_t prim = prim_ids[slot];
    const Face& f = faces[prim];
    return {prim, lerp(start[f[0]], end[f[0]], t), lerp(start[f[1]], end[f[1]], t),
            lerp(start[f[2]], end[f[2]], t)};
  }
};

/// Nearest hit among the triangles of the leaves the ray reaches. Of triangles hit at exactly
/// the same t (a shared edge, a duplicate) the lowest index wins, as in the brute-force
/// reference: the answer then depends only on the triangles, never on the tree's shape or the
/// order of a leaf, so eager and lazy trees (and the reference) agree to the bit.
template <class NodeSource, class Triangles>
Hit intersect_triangles(const NodeSource& nodes, const BBox& bounds, const Triangles& triangle,
                        const Ray& ray) {
  const WatertightRay w = make_watertight_ray(ray);
  Hit hit;
  float tmax = ray.tmax;
  traverse_bih(nodes, bounds, ray, tmax,
               [&](std::uint32_t first, std::uint32_t count, float& nearest) {
                 for (std::uint32_t i = first; i < first + count; ++i) {
                   const LeafTriangle tri = triangle(i);
                   // Once something is hit, test up to and including its t, to see ties.
                   const float bound = hit.found() ? next_float_up(nearest) : nearest;
                   TriangleHit th;
                   if (intersect_triangle(w, tri.a, tri.b, tri.c, ray.tmin, bound, th) &&
                       (th.t < nearest || tri.prim < hit.prim)) {
                     hit = {th.t, tri.prim, th.u, th.v};
                     nearest = th.t;
                   }
                 }
                 return false;
               });
  return hit;
}

/// True if any triangle is hit in (tmin, tmax); stops at the first one found.
template <class NodeSource, class Triangles>
bool occluded_triangles(const NodeSource& nodes, const BBox& bounds, const Triangles& triangle,
                        const Ray& ray) {
  const WatertightRay w = make_watertight_ray(ray);
  bool hit = false;
  float tmax = ray.tmax;
  traverse_bih(nodes, bounds, ray, tmax,
               [&](std::uint32_t first, std::uint32_t count, float& limit) {
                 for (std::uint32_t i = first; i < first + count; ++i) {
                   const LeafTriangle tri = triangle(i);
                   TriangleHit th;
                   if (intersect_triangle(w, tri.a, tri.b, tri.c, ray.tmin, limit, th))
                     return hit = true;
                 }
                 return false;
               });
  return hit;
}

}  // namespace bihrt
