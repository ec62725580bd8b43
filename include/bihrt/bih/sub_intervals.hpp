// Sub-interval pair trees: a keyframe pair whose triangles move far is served by S trees, each
// over one of S equal sub-intervals of the pair, and the ray's time picks the tree.
//
// A pair tree's topology is fixed over its interval, so a triangle that moves far stretches
// every node above it along its whole path; the planes blended to the ray's time
// (keyframe_planes.hpp) follow the motion only where a node's triangles move together. A tree
// over a sub-interval has 1/S of the motion to cover. Only the trees' bounds and planes come
// from the sub-interval ends: at a leaf the triangle is still blended between the pair's
// keyframes at the ray's own time, so the hits are those of one tree per pair, bit for bit.
//
// Why that is exact: S is a power of two, so a sub-interval's ends s/S and a ray's time within
// it, t*S - s, are exact floats, and the exact line from keyframe k to k+1 passes through each
// vertex's exact positions at s/S and (s+1)/S. The ends are those positions blended in floats
// and padded by more than the rounding of that blend and of the traced vertex's blend at any t
// (sub_interval_end()), so the traced vertex lies between the padded ends' bounds blended to t,
// and the pair-tree planes blended between them bound it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/vertex_bounds.hpp"

namespace bihrt {

/// Most sub-intervals per keyframe pair.
inline constexpr std::uint32_t kMaxSubIntervals = 8;

/// Whether `count` sub-intervals per pair can be built: a power of two up to kMaxSubIntervals.
constexpr bool valid_sub_interval_count(std::uint32_t count) {
  return count >= 1 && count <= kMaxSubIntervals && (count & (count - 1)) == 0;
}

/// Each vertex at one end of a sub-interval, in a padded box.
struct SubIntervalEnd {
  std::vector<Vec3> lo, hi;
  VertexBounds bounds() const { return {lo, hi}; }
};

/// The end at local time `t` (an exact multiple of 1/S) of the pair from `start` to `end`.
void sub_interval_end(std::span<const Vec3> start, std::span<const Vec3> end, float t,
                      SubIntervalEnd& out);

/// How much larger the triangles' boxes over each of `count` sub-intervals of the pair are than
/// their boxes at the sub-intervals' ends: the sum of the union boxes' areas over the sum of
/// the ends' mean areas (1 for a still pair; it grows with the motion).
double union_area_ratio(std::span<const Face> faces, std::span<const Vec3> start,
                        std::span<const Vec3> end, std::uint32_t count);

/// The union box area ratio above which `--sub-intervals auto` splits a pair further.
inline constexpr double kMaxUnionAreaRatio = 2.0;

/// What `--sub-intervals auto` builds for a pair: the fewest sub-intervals (1, 2, 4 or 8) whose
/// union_area_ratio() is at most kMaxUnionAreaRatio, else kMaxSubIntervals.
std::uint32_t choose_sub_intervals(std::span<const Face> faces, std::span<const Vec3> start,
                                   std::span<const Vec3> end);

}  // namespace bihrt
