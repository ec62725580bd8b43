// Temporal SAH (Bittner & Meister 2015, "T-SAH: Animation Optimized Bounding Volume
// Hierarchies"): keyframe-pair trees whose splits minimise the SAH cost averaged over the times
// the tree serves, rather than the cost of the union boxes.
//
// A pair tree's clip planes are stored at both ends of its interval and blended to the ray's
// time (keyframe_planes.hpp), so a ray at time t pays the cost of the tree at t: each node's
// region is the root box cut by the planes above it, blended to t. The union SAH of node_split
// scores a split by the union boxes' planes, which bound the triangles' whole sweep and which no
// ray sees. The temporal SAH bins each triangle's boxes at both ends, blends each candidate
// plane to a few sample times, and sums over them the children's regions at each time times
// their triangle counts: the greedy choice for the tree's SAH cost summed over those times.
// Nodes are still binned and partitioned by their union boxes' centres, as the union SAH does.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/bih/vertex_bounds.hpp"

namespace bihrt {

/// Most sample times a temporal SAH averages over (BihConfig::temporal_sah_samples).
inline constexpr std::uint32_t kMaxTemporalSahSamples = 8;

/// A triangle's boxes at the two ends of the interval its pair tree serves.
struct EndBoxes {
  BBox first, second;
};

/// Each triangle's EndBoxes, by triangle index.
void make_end_boxes(std::span<const Face> faces, const VertexBounds& first,
                    const VertexBounds& second, std::vector<EndBoxes>& out);

/// Local time of sample `i` of `samples` (1 to kMaxTemporalSahSamples): evenly spaced over
/// [0, 1], both ends included; a single sample sits at 0.5.
float temporal_sah_time(std::uint32_t i, std::uint32_t samples);

/// A SAH tree over `refs` (each triangle's box over the whole interval, as make_union_prim_refs
/// gives, which it reorders and whose keys it sets), each split scored by the temporal SAH over
/// config.temporal_sah_samples times with the boxes of `end_boxes` (indexed by ref.prim).
/// Otherwise as build_bih() with the SAH heuristic: same bins, traversal cost and leaf rule.
void build_temporal_sah_bih(std::span<PrimRef> refs, std::span<const EndBoxes> end_boxes,
                            const BihConfig& config, BihTree& tree);

}  // namespace bihrt
