// Empty-space cuts: a conversion step from a built BIH to a tighter one with the same leaves.
//
// A BIH node's region, what a ray must cross to reach it, is the root box cut only by the
// planes of the nodes above it (tree_stats.hpp). The global heuristic splits one axis per
// node, so on the other axes a node's region stays as wide as its ancestors', and it can
// overhang the node's triangles by far: the surface area cost of a global-heuristic tree taken
// with these regions is several times that of the same topology with tight boxes. Wächter &
// Keller (2006) cut such empty volume off with nodes whose one child is empty; here a node
// whose region overhangs its triangles on a side by more than config.min_overhang of the
// region's extent on that axis gets a chain of such cuts above it (bih_node.hpp: the empty
// side's plane at infinity, so traversal never enters it), widest overhang first.
//
// A cut is an ordinary BihNode, so every traversal of the node array (scalar or packets)
// takes the cut tree as it is; prim_ids and every leaf's range stay as they were. The step is
// two linear passes, one bottom-up over the leaves' triangle boxes (which a tree just built by
// the sorted walk spares: the walk leaves each node's box behind) and one top-down writing the
// new node array, both on all cores; its memory is reused from frame to frame. The lazy tree
// (lazy_bih.hpp) makes the same cuts node by node as it builds, by the same rule
// (src/bih/cut_choice.hpp).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_node.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/bih/triangle_leaf.hpp"

namespace bihrt {

/// Memory that add_empty_space_cuts() reuses from one call to the next.
struct EmptySpaceCutScratch {
  std::vector<NodeFacts> facts;  ///< what the bottom-up pass learns, by the input's node index
  std::vector<BihNode> nodes;    ///< the new node array, swapped with the tree's
  std::vector<BBox> prim_boxes;  ///< refs' boxes by triangle index (the PrimRef overload)
};

/// Replaces tree.nodes with the same tree plus empty-space cuts, for leaf slot s holding a
/// triangle within the box of slot_triangles[s]. Cuts already in the tree are dropped and
/// decided afresh, so a tree refitted with its cuts can be cut again. Keeps prim_ids, bounds
/// and every leaf's range; sets node_count and node_slots. Both node arrays only ever grow,
/// so a tree rebuilt and cut every frame does not allocate.
void add_empty_space_cuts(BihTree& tree, std::span<const TriangleVertices> slot_triangles,
                          const EmptySpaceCutConfig& config, EmptySpaceCutScratch& scratch);

/// As above, for a tree that build_frame_bih() has just built or refit_frame_bih() just
/// refitted with `build`: they left each node's facts in build.node_facts, so only the
/// top-down pass remains (a subtree built by partitioning is gathered on the way).
void add_empty_space_cuts(BihTree& tree, std::span<const TriangleVertices> slot_triangles,
                          BihBuildScratch& build, const EmptySpaceCutConfig& config,
                          EmptySpaceCutScratch& scratch);

/// As the first, for a tree built over `refs` (in any order): triangle p lies within the box of
/// the ref whose prim is p (the precomputed trees' union boxes).
void add_empty_space_cuts(BihTree& tree, std::span<const PrimRef> refs,
                          const EmptySpaceCutConfig& config, EmptySpaceCutScratch& scratch);

}  // namespace bihrt
