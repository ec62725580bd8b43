// StillPart: the tree of an animation's still triangles as a strategy over its moving ones sees
// it (still_parts.hpp), so that one batch call traces both trees in the same packets.
//
// Traced as two batches, the moving part's pass paid again for everything but the traversal:
// copying the rays, gathering them into lanes, clipping them to a box that most of them miss
// (about a fifth of the fairy's primary-ray trace). Traced in the same packets, each packet
// goes on from the still tree to the moving one with its lanes' nearest hits so far (or, for
// occlusion rays, with the lanes the still tree left open).
#pragma once

#include <cstdint>
#include <span>

#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/triangle_leaf.hpp"

namespace bihrt {

struct StillPart {
  const BihTree& tree;          ///< over the still triangles, named as in the whole mesh
  GatheredTriangles triangles;  ///< the still tree's leaf triangles
  /// moving_names[i]: the whole mesh's index of triangle i of the moving part, which is what
  /// the strategy tracing it calls triangle i.
  std::span<const std::uint32_t> moving_names;
  /// is_still[p]: whether triangle p of the whole mesh is in the still tree.
  std::span<const std::uint8_t> is_still;

  /// A hit of the moving part, its triangle named as in the whole mesh.
  Hit in_whole_mesh(Hit moving) const {
    if (moving.found()) moving.prim = moving_names[moving.prim];
    return moving;
  }
};

/// The nearer of two hits of one ray, the lower triangle index on a tie: what one structure
/// over the triangles of both would have answered.
inline Hit nearer(const Hit& a, const Hit& b) {
  if (!b.found()) return a;
  if (!a.found()) return b;
  return b.t < a.t || (b.t == a.t && b.prim < a.prim) ? b : a;
}

/// Leaf triangles named anew: a part's triangles with the whole mesh's indices, so that the tie
/// rule (the lowest index wins) sees the indices it would see in one tree over the whole mesh.
template <class Triangles>
struct RenamedTriangles {
  Triangles triangles;
  std::span<const std::uint32_t> names;
  LeafTriangle operator()(std::uint32_t slot) const {
    LeafTriangle tri = triangles(slot);
    tri.prim = names[tri.prim];
    return tri;
  }
};

/// intersect_triangles over the still tree and then the given one (its triangles renamed), as
/// one scene: the second looks no farther than the first one's hit, up to and including its t
/// so that a tie there still goes to the lower index.
template <class Nodes, class Triangles>
Hit intersect_after_still(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                          const Triangles& triangles, const Ray& ray) {
  const Hit first = intersect_triangles(still.tree, still.tree.bounds, still.triangles, ray);
  Ray rest = ray;
  if (first.found()) rest.tmax = next_float_up(first.t);
  const RenamedTriangles<Triangles> renamed{triangles, still.moving_names};
  return nearer(first, intersect_triangles(nodes, bounds, renamed, rest));
}

/// occluded_triangles over the still tree and then the given one, as one scene.
template <class Nodes, class Triangles>
bool occluded_after_still(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                          const Triangles& triangles, const Ray& ray) {
  return occluded_triangles(still.tree, still.tree.bounds, still.triangles, ray) ||
         occluded_triangles(nodes, bounds, triangles, ray);
}

}  // namespace bihrt
