// Leaf callbacks that intersect triangles, and the two queries built from them.
//
// Where a leaf's vertices come from is a policy: a frame's blended positions (eager, lazy), or
// two keyframes blended to the ray's own time (precomputed). Both blend through lerp() in
// vec3.hpp, so a precomputed tree at local time t tests bit for bit the triangles that an eager
// tree built at t tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include "bihrt/animation.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/watertight.hpp"

namespace bihrt {

/// Vertices stored for the frame.
struct FrameVertices {
  std::span<const Vec3> positions;
  Vec3 operator()(std::uint32_t i) const { return positions[i]; }
};

/// Vertices blended between two keyframes at local time t, on demand.
struct BlendedVertices {
  std::span<const Vec3> start, end;
  float t;
  Vec3 operator()(std::uint32_t i) const { return lerp(start[i], end[i], t); }
};

/// What traversal needs to know of a tree: its nodes, bounds and leaf ids.
template <class NodeSource>
struct TreeView {
  const NodeSource& nodes;
  const BBox& bounds;
  std::span<const std::uint32_t> prim_ids;
};

/// Nearest hit among the triangles of the leaves the ray reaches. Of triangles hit at exactly
/// the same t (a shared edge, a duplicate) the lowest index wins, as in the brute-force
/// reference: the answer then depends only on the triangles, never on the tree's shape or the
/// order of a leaf, so eager and lazy trees (and the reference) agree to the bit.
template <class NodeSource, class Vertices>
Hit intersect_triangles(const TreeView<NodeSource>& tree, std::span<const Face> faces,
                        const Vertices& vertex, const Ray& ray) {
  const WatertightRay w = make_watertight_ray(ray);
  Hit hit;
  float tmax = ray.tmax;
  traverse_bih(tree.nodes, tree.bounds, ray, tmax,
               [&](std::uint32_t first, std::uint32_t count, float& nearest) {
                 for (std::uint32_t i = first; i < first + count; ++i) {
                   const std::uint32_t prim = tree.prim_ids[i];
                   const Face& f = faces[prim];
                   // Once something is hit, test up to and including its t, to see ties.
                   const float bound = hit.found() ? std::nextafter(nearest, kInfinity) : nearest;
                   TriangleHit th;
                   if (intersect_triangle(w, vertex(f[0]), vertex(f[1]), vertex(f[2]), ray.tmin,
                                          bound, th) &&
                       (th.t < nearest || prim < hit.prim)) {
                     hit = {th.t, prim, th.u, th.v};
                     nearest = th.t;
                   }
                 }
                 return false;
               });
  return hit;
}

/// True if any triangle is hit in (tmin, tmax); stops at the first one found.
template <class NodeSource, class Vertices>
bool occluded_triangles(const TreeView<NodeSource>& tree, std::span<const Face> faces,
                        const Vertices& vertex, const Ray& ray) {
  const WatertightRay w = make_watertight_ray(ray);
  bool hit = false;
  float tmax = ray.tmax;
  traverse_bih(
      tree.nodes, tree.bounds, ray, tmax,
      [&](std::uint32_t first, std::uint32_t count, float& limit) {
        for (std::uint32_t i = first; i < first + count; ++i) {
          const Face& f = faces[tree.prim_ids[i]];
          TriangleHit th;
          if (intersect_triangle(w, vertex(f[0]), vertex(f[1]), vertex(f[2]), ray.tmin, limit, th))
            return hit = true;
        }
        return false;
      });
  return hit;
}

}  // namespace bihrt
