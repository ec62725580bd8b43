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

/// A mix of rays against `bounds`: from outside towards the box, starting inside it, aimed at
/// vertices and edge midpoints of the given positions, and axis-parallel ones.
std::vector<Ray> make_test_rays(const Animation& animation, float time, std::size_t count,
                                std::uint32_t seed);

}  // namespace bihrt::test
