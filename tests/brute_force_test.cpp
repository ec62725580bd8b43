#include "bihrt/brute_force.hpp"

#include <gtest/gtest.h>

#include "test_scenes.hpp"

namespace bihrt {
namespace {

TEST(BruteForce, HitsAQuadAtAKnownDistance) {
  // Two triangles making the square [-1,1]^2 at z = 5.
  const auto quad =
      Animation::create({{0, 1, 2}, {0, 2, 3}}, {{{-1, -1, 5}, {1, -1, 5}, {1, 1, 5}, {-1, 1, 5}}});
  ASSERT_TRUE(quad);
  Ray ray{{0.25f, 0.5f, 0.0f}, {0.0f, 0.0f, 2.0f}};
  const Hit hit = intersect_brute_force(quad->faces(), quad->keyframe(0), ray);
  ASSERT_TRUE(hit.found());
  EXPECT_FLOAT_EQ(hit.t, 2.5f);  // direction has length 2
  // Barycentrics reconstruct the hit point.
  const Face f = quad->faces()[hit.prim];
  const auto p = quad->keyframe(0);
  const Vec3 point = (1 - hit.u - hit.v) * p[f[0]] + hit.u * p[f[1]] + hit.v * p[f[2]];
  EXPECT_NEAR(point.x, 0.25f, 1e-6f);
  EXPECT_NEAR(point.y, 0.5f, 1e-6f);

  ray.origin.x = 1.5f;
  EXPECT_FALSE(intersect_brute_force(quad->faces(), quad->keyframe(0), ray).found());
  ray.origin.x = 0.0f;
  ray.tmax = 2.4f;
  EXPECT_FALSE(occluded_brute_force(quad->faces(), quad->keyframe(0), ray));
  ray.tmax = 2.6f;
  EXPECT_TRUE(occluded_brute_force(quad->faces(), quad->keyframe(0), ray));
}

TEST(BruteForce, WatertightOnSharedEdgesAndVerticesOfAClosedMesh) {
  const Animation sphere = test::make_sphere(16, 24);
  const auto positions = sphere.keyframe(0);
  int misses = 0;
  for (const Face& f : sphere.faces()) {
    const Vec3 targets[] = {positions[f[0]], (positions[f[0]] + positions[f[1]]) * 0.5f,
                            (positions[f[1]] + positions[f[2]]) * 0.5f};
    for (const Vec3& target : targets) {
      // From the centre outwards: every ray must leave the closed sphere through some triangle.
      const Ray ray{{0.01f, -0.02f, 0.015f}, target - Vec3{0.01f, -0.02f, 0.015f}};
      if (!intersect_brute_force(sphere.faces(), positions, ray).found()) ++misses;
    }
  }
  EXPECT_EQ(misses, 0);
}

TEST(BruteForce, StrategyUsesTheRayTimeWhenItHasOne) {
  const Animation cube = test::make_cube(3, {10.0f, 0.0f, 0.0f});
  BruteForceStrategy brute(cube);
  brute.prepare(0.0f);
  Ray ray{{0.5f, 0.5f, -5.0f}, {0.0f, 0.0f, 1.0f}};
  EXPECT_TRUE(brute.intersect(ray).found());
  ray.time = 1.0f;  // the cube has moved 10 to the side
  EXPECT_FALSE(brute.intersect(ray).found());
  ray.origin.x += 10.0f;
  EXPECT_TRUE(brute.intersect(ray).found());
}

}  // namespace
}  // namespace bihrt
