// Strategy::count_traversal: the nodes and triangle tests the bench reports per ray.
#include <gtest/gtest.h>

#include "bihrt/brute_force.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt::test {
namespace {

Ray ray_from(Vec3 origin, Vec3 direction) {
  Ray ray;
  ray.origin = origin;
  ray.direction = direction;
  return ray;
}

// A unit cube is 12 triangles: with leaves of up to 16 the tree is one leaf, so a ray that
// enters its box visits exactly one node and tests all 12 triangles; one that misses the box
// visits nothing.
TEST(TraversalCounts, OneLeafTreeCountsOneNodeAndEveryTriangle) {
  const Animation cube = make_cube(2, {0.1f, 0.0f, 0.0f});
  BihConfig config;
  config.max_leaf_size = config.sah_max_leaf_size = 16;
  for (const std::string_view name : kTreeStrategies) {
    auto strategy = make_strategy(name, cube, config);
    ASSERT_TRUE(strategy.ok()) << name;
    (*strategy)->prepare(0.5f);
    const Ray through = ray_from({0.5f, 0.5f, 5.0f}, {0.0f, 0.0f, -1.0f});
    const Ray beside = ray_from({5.0f, 5.0f, 5.0f}, {0.0f, 0.0f, -1.0f});
    const TraversalCounts hit = (*strategy)->count_traversal(std::span(&through, 1));
    EXPECT_EQ(hit.rays, 1u) << name;
    EXPECT_EQ(hit.nodes, 1u) << name;
    EXPECT_EQ(hit.triangles, 12u) << name;
    const TraversalCounts miss = (*strategy)->count_traversal(std::span(&beside, 1));
    EXPECT_EQ(miss.rays, 1u) << name;
    EXPECT_EQ(miss.nodes, 0u) << name;
    EXPECT_EQ(miss.triangles, 0u) << name;
  }
}

// On a real tree the counts add up over rays, and a tree tests far fewer triangles than brute
// force would (every triangle for every ray).
TEST(TraversalCounts, CountsAddUpAndTreesTestFewerTrianglesThanBruteForce) {
  const Animation sphere = make_sphere(40, 80, 1.0f, 2);
  const std::vector<Ray> rays = make_test_rays(sphere, 0.25f, 400, 7);
  for (const std::string_view name : kTreeStrategies) {
    auto strategy = make_strategy(name, sphere);
    ASSERT_TRUE(strategy.ok()) << name;
    (*strategy)->prepare(0.25f);
    const TraversalCounts all = (*strategy)->count_traversal(rays);
    TraversalCounts halves = (*strategy)->count_traversal(std::span(rays).first(200));
    halves += (*strategy)->count_traversal(std::span(rays).subspan(200));
    EXPECT_EQ(all.rays, rays.size()) << name;
    EXPECT_EQ(all.nodes, halves.nodes) << name;
    EXPECT_EQ(all.triangles, halves.triangles) << name;
    EXPECT_GT(all.nodes, all.rays) << name;
    EXPECT_LT(all.triangles, all.rays * sphere.triangle_count() / 20) << name;
  }
  BruteForceStrategy brute(sphere);
  EXPECT_EQ(brute.count_traversal(rays).rays, 0u);
}

}  // namespace
}  // namespace bihrt::test
