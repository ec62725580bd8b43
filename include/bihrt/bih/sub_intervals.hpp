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

#include <algorithm>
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

/// Which of `count` sub-intervals local time `t` in [0, 1] falls in, and the time within it.
struct SubIntervalTime {
  std::uint32_t sub;
  float t;
};
inline SubIntervalTime locate_sub_interval(float t, std::uint32_t count) {
  // count is a power of two: the scaled time and its part past the sub-interval's start are
  // exact, and t = 1 belongs to the last sub-interval.
  const float scaled = t * float(count);
  const std::uint32_t sub = std::min(count - 1, static_cast<std::uint32_t>(scaled));
  return {sub, scaled - float(sub)};
}

/// `--sub-intervals auto` doubles a pair's trees while doing so lowers their SAH cost,
/// averaged over the pair's time, by at least this fraction. Measured (README, keyframe-pair
/// trees): one doubling lowers it by 0-6% on the built-ins and by 46-54%, then 15-18%, then
/// 6-9% on the hand keeping every 8th keyframe. A per-triangle measure of motion tried first
/// (each triangle's union box's area over its boxes' at the ends: 2.4 to 7 on the built-ins)
/// asked for 2 to 8 trees per pair there, at 2 to 8 times the memory, for those few percent.
inline constexpr double kMinSubIntervalGain = 0.1;

/// Whether trees over twice as many sub-intervals, of time-averaged SAH cost `doubled_cost`,
/// are worth building instead of those of cost `cost`.
constexpr bool doubling_sub_intervals_pays(double cost, double doubled_cost) {
  return doubled_cost < (1.0 - kMinSubIntervalGain) * cost;
}

}  // namespace bihrt
