// Small scenes and ray sets that the tests build for themselves.
#pragma once

#include <cstdint>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/ray.hpp"

namespace bihrt::test {

/// An axis-aligned unit cube [0,1]^3 as 12 triangles, optionally moving by `offset` per
/// keyframe over `keyframes` keyframes.
Animation make_cube(std::size_t keyframes = 1, Vec3 offset = {});

/// A closed, finely tessellated UV sphere (shared vertices), radius r at the origin.
Animation make_sphere(int rings, int segments, float radius = 1.0f, std::size_t keyframes = 1);

/// `count` random triangles in the box [-1,1]^3 over `keyframes` keyframes, each keyframe
/// jittered by up to `motion`.
Animation make_triangle_soup(std::size_t count, std::size_t keyframes, float motion,
                             std::uint32_t seed);

/// `count` small rigid triangles in [-1,1]^3 that each fly by a random offset of up to
/// `distance` along every axis from one keyframe to the next: large motion per keyframe, whose
/// union boxes are streaks far larger than the triangles.
Animation make_flying_triangles(std::size_t count, std::size_t keyframes, float distance,
                                std::uint32_t seed);

/// A still sphere of radius 1 at the origin with moving triangles around it, for the still
/// parts apart (still_parts.hpp): triangle 0 moves, the sphere's triangles follow, then a moving
/// soup of 60, and a last moving triangle. The first and the last one each lie exactly on a
/// still triangle at keyframe 0 and move away after it: ties that the lower index must win,
/// the moving one's in the first case and the still one's in the second. The last one's index
/// in the moving part alone (61) is below the still triangle's (101), so a tie decided by it
/// goes the wrong way.
Animation make_mostly_still(std::size_t keyframes);

/// Rays from the origin through (and around) the centres of the first and the last triangle of
/// make_mostly_still() at keyframe 0: the ties between the still and the moving part.
std::vector<Ray> make_tie_rays(const Animation& mostly_still);

/// A mix of rays against `bounds`: from outside towards the box, starting inside it, aimed at
/// vertices and edge midpoints of the given positions, and axis-parallel ones.
std::vector<Ray> make_test_rays(const Animation& animation, float time, std::size_t count,
                                std::uint32_t seed);

/// Finite segments of `rays` around their reference hits `hits` (the nearest hit of each ray
/// on its whole length): for a ray hit at t, segments ending just before t, at t (the interval
/// is open, so t is outside), just after t, starting at t, and a window of a few ulps around
/// t; for a miss, a random finite window. tmin > 0 in most, so that a tmin ignored or taken as
/// zero shows. The expected answers are not given: trace the segments with the reference.
std::vector<Ray> make_interval_rays(const std::vector<Ray>& rays, const std::vector<Hit>& hits,
                                    std::uint32_t seed);

/// Global times for rays that carry their own: random ones over [0, K-1] mixed with every
/// keyframe time k and the floats either side of it (where one keyframe pair ends and the
/// next begins), and the ends 0 and K-1. Consecutive entries differ, so one batch mixes pairs.
std::vector<float> make_mixed_times(const Animation& animation, std::size_t count,
                                    std::uint32_t seed);

}  // namespace bihrt::test
