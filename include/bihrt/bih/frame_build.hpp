// A frame of the rebuilding strategies: the mesh blended to global time T, and the trees that
// the eager and lazy strategies build over it.
//
// All of this is paid every frame, so it touches each triangle as few times as it can: the
// blend yields the mesh's box, one pass over the triangles yields their keys (global_grid.hpp),
// and the eager build goes from the sorted keys straight to leaves holding the triangles'
// vertices, with no array of boxes in between.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/bih/triangle_leaf.hpp"

namespace bihrt {

struct BlendedFrame {
  std::vector<Vec3> positions;  ///< the vertices at T
  BBox bounds;                  ///< the box of the triangles at T
  GlobalGrid grid;              ///< the global heuristic's grid over `bounds`

  void blend(const Animation& animation, float time);
};

/// Refs of every triangle of the frame, their keys set: the lazy tree's input. Returns their
/// summary (box and key bits), gathered in the same parallel pass, for the root's task
/// (root_task()).
RefsSummary make_keyed_prim_refs(std::span<const Face> faces, const BlendedFrame& frame,
                                 std::vector<PrimRef>& out);

/// The eager strategy's tree of the frame: the BIH that build_bih() makes of the frame's refs,
/// with the triangles' ids in tree.prim_ids and their vertices in leaf order in `triangles`
/// (GatheredTriangles). The tree is the lazy tree's, node for node.
void build_frame_bih(std::span<const Face> faces, const BlendedFrame& frame,
                     const BihConfig& config, BihTree& tree, BihBuildScratch& scratch,
                     std::vector<TriangleVertices>& triangles);

/// The nodes of a tree in the order refit_frame_bih() visits them, as linear sweeps rather
/// than a recursion, which costs more per node than a refit's own work. The subtrees at depth
/// kTaskDepth are the parallel tasks. A task refits its leaves first, the empty sides of its
/// cuts before the rest (interleaved, their zero-length loops were mispredicted), the others
/// in the tree's order (their slots in turn), then its inner nodes, children before parents
/// (post-order), with no test of whether a node is a leaf. The nodes above the tasks come in
/// `top`, in post-order. Valid for the tree it was made for until its nodes change (a build,
/// cuts); empty means not made yet.
struct RefitOrder {
  static constexpr std::uint32_t kTaskDepth = 5;

  struct Run {
    std::uint32_t begin, end;
  };
  struct Task {
    Run leaves;  ///< a run of `leaves`
    Run inner;   ///< a run of `inner`, the task's root last (unless the root is a leaf)
  };
  std::vector<std::uint32_t> leaves;
  std::vector<std::uint32_t> inner;
  std::vector<Task> tasks;
  std::vector<std::uint32_t> top;
  std::vector<Face> slot_faces;  ///< the face of each leaf slot: read in order, not through ids

  bool empty() const { return top.empty(); }
  std::size_t memory_bytes() const {
    return (leaves.size() + inner.size() + top.size()) * sizeof(std::uint32_t) +
           tasks.size() * sizeof(Task) + slot_faces.size() * sizeof(Face);
  }
  void clear() {
    leaves.clear();
    inner.clear();
    tasks.clear();
    top.clear();
    slot_faces.clear();
  }
};

/// Refits a tree from build_frame_bih() to a new frame of the same animation: the same nodes
/// and leaves, with every clip plane and leaf triangle recomputed from the frame's positions,
/// which makes it a valid BIH of the new shape however far the triangles moved. Much cheaper
/// than a build (one pass over the nodes, no sort), but the tree loosens as the shape departs
/// from the one it was built for. Returns the refitted tree's looseness: the sum over nodes of
/// the half area of their boxes, each leaf's weighted by its triangle count, over the root's
/// (the surface area heuristic of the boxes, which a caller compares across frames to decide
/// when to rebuild). With `regather` false the leaf triangles are taken as they are (they
/// already hold the frame's vertices), and only the planes and the looseness are computed.
/// Like a build, leaves each node's facts in scratch.node_facts for the empty-space cuts; a
/// tree with cuts is refitted with them (their empty sides stay at infinity). `order` is the
/// tree's RefitOrder, made here if empty; without one, a temporary one is made.
double refit_frame_bih(std::span<const Face> faces, const BlendedFrame& frame, BihTree& tree,
                       std::span<TriangleVertices> triangles, BihBuildScratch& scratch,
                       bool regather = true, RefitOrder* order = nullptr);

}  // namespace bihrt
