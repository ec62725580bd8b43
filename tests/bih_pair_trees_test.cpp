// Better keyframe-pair trees: the temporal SAH (temporal_sah.hpp) and sub-interval trees
// (sub_intervals.hpp) give the hits of brute force at every time of a pair, sub-interval ends
// included, and cheaper trees over the pair's times where the motion is large.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/bih/sub_intervals.hpp"
#include "bihrt/brute_force.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

BihConfig sah_config(std::uint32_t temporal_sah_samples, std::uint32_t sub_intervals = 1) {
  BihConfig config;
  config.heuristic = SplitHeuristic::kSah;
  config.temporal_sah_samples = temporal_sah_samples;
  config.sub_intervals = sub_intervals;
  return config;
}

BihConfig global_config(std::uint32_t sub_intervals) {
  BihConfig config;
  config.sub_intervals = sub_intervals;
  return config;
}

/// `animation` with keyframe k moved by `offset` for even k and by -`offset` for odd k: every
/// triangle crosses the origin from far away in each pair, so that its coordinates near the
/// middle of the pair are far smaller than the rounding of its blend.
Animation swinging_by(const Animation& animation, Vec3 offset) {
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < animation.keyframe_count(); ++k) {
    frames.emplace_back(animation.keyframe(k).begin(), animation.keyframe(k).end());
    for (Vec3& p : frames.back()) p += k % 2 == 0 ? offset : -offset;
  }
  auto moved = Animation::create(
      std::vector<Face>(animation.faces().begin(), animation.faces().end()), std::move(frames));
  EXPECT_TRUE(moved);
  return std::move(moved).value();
}

/// Rays that each carry their own time: `times` (global), one ray of make_test_rays per time.
std::vector<Ray> rays_at_own_times(const Animation& animation, const std::vector<float>& times) {
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < times.size(); ++i) {
    // Each kind of test ray in turn: some aimed exactly at a vertex or edge at the ray's time.
    Ray ray = test::make_test_rays(animation, times[i], 5, std::uint32_t(7 + i))[i % 5];
    ray.time = times[i];
    rays.push_back(ray);
  }
  return rays;
}

/// Global times over every pair: make_mixed_times's, and the ends of every sub-interval of up
/// to 8 per pair with the floats either side of each.
std::vector<float> times_with_sub_interval_ends(const Animation& animation, std::size_t count) {
  std::vector<float> times = test::make_mixed_times(animation, count, 3);
  for (std::uint32_t pair = 0; pair < animation.pair_count(); ++pair)
    for (int eighth = 0; eighth <= 8; ++eighth) {
      const float t = float(pair) + float(eighth) / 8.0f;
      for (const float near : {std::nextafter(t, -1.0f), t, std::nextafter(t, 1e9f)})
        if (near >= 0.0f && near <= animation.duration()) times.push_back(near);
    }
  return times;
}

/// The precomputed trees made with `config` answer rays at their own times as brute force does:
/// nearest hits bit for bit, any-hit answers, single rays and batches.
void expect_own_time_rays_match_brute_force(const Animation& animation, const BihConfig& config,
                                            std::size_t ray_count, double min_hit_fraction) {
  const std::vector<Ray> rays =
      rays_at_own_times(animation, times_with_sub_interval_ends(animation, ray_count));
  const BruteForceStrategy reference(animation);
  const test::Answers want = test::answers_of(reference, rays);
  std::size_t hits = 0;
  for (const Hit& hit : want.hits) hits += hit.found();
  EXPECT_GT(double(hits), min_hit_fraction * double(rays.size())) << "too few hits to test";
  const PrecomputedStrategy trees(animation, config);
  std::string first;
  EXPECT_EQ(test::count_differences_from(trees, want, rays, first), 0u) << first;
}

/// Local times over one pair, every sub-interval end of up to 8 included.
const std::vector<float> kEighths = {0.0f,   0.125f, 0.25f,  0.375f, 0.5f,
                                     0.625f, 0.75f,  0.875f, 1.0f};

/// The SAH cost of the pair tree at each of `times`, averaged: what a ray at a random time of
/// the pair pays on average.
double time_averaged_sah_cost(const PrecomputedStrategy& trees, const std::vector<float>& times) {
  double sum = 0.0;
  for (const float time : times) sum += bih_tree_stats(trees, time)->sah_cost;
  return sum / double(times.size());
}

TEST(TemporalSah, TreesMatchBruteForceAtEveryTime) {
  const Animation soup = test::make_triangle_soup(3000, 4, 0.3f, 12);
  const Animation flying = test::make_flying_triangles(2000, 3, 1.5f, 4);
  for (const std::uint32_t samples : {1u, 3u, 8u}) {
    expect_own_time_rays_match_brute_force(soup, sah_config(samples), 4000, 0.1);
    // Small triangles scattered along their paths: most rays miss.
    expect_own_time_rays_match_brute_force(flying, sah_config(samples), 4000, 0.03);
  }
  // Every tree strategy, each prepared at a frame time, with the temporal SAH's config.
  test::expect_tree_strategies_match_reference(flying, {0.0f, 0.3f, 1.0f, 1.7f, 2.0f}, 2000, 0.05f,
                                               sah_config(3));
}

TEST(TemporalSah, LowersTheTimeAveragedCostWhereTrianglesMoveFar) {
  // One pair whose triangles cross the whole scene: the union boxes are streaks, the boxes at
  // any one time small.
  const Animation flying = test::make_flying_triangles(4000, 2, 2.0f, 9);
  const std::vector<float> times = {0.0f, 0.125f, 0.25f, 0.375f, 0.5f, 0.625f, 0.75f, 0.875f, 1.0f};
  const double union_cost =
      time_averaged_sah_cost(PrecomputedStrategy(flying, sah_config(0)), times);
  const double temporal_cost =
      time_averaged_sah_cost(PrecomputedStrategy(flying, sah_config(3)), times);
  EXPECT_LT(temporal_cost, 0.9 * union_cost)
      << "union " << union_cost << ", temporal " << temporal_cost;
}

TEST(TemporalSah, ChangesNothingWithoutSamplesOrWithUnionPlanes) {
  // Off, or with the union planes that it does not model, the trees are the union SAH's.
  const Animation flying = test::make_flying_triangles(1500, 2, 1.0f, 5);
  BihConfig union_planes = sah_config(3);
  union_planes.keyframe_planes = false;
  BihConfig union_sah = sah_config(0);
  union_sah.keyframe_planes = false;
  const PrecomputedStrategy off(flying, sah_config(0)), on(flying, sah_config(3));
  const PrecomputedStrategy a(flying, union_planes), b(flying, union_sah);
  EXPECT_EQ(a.tree_at({0, 0.5f}).prim_ids, b.tree_at({0, 0.5f}).prim_ids);
  EXPECT_NE(on.tree_at({0, 0.5f}).prim_ids, off.tree_at({0, 0.5f}).prim_ids);
}

TEST(SubIntervals, TreesMatchBruteForceAtEveryTimeAndAtEverySubIntervalEnd) {
  const Animation soup = test::make_triangle_soup(2000, 3, 0.3f, 13);
  const Animation flying = test::make_flying_triangles(2000, 3, 1.5f, 6);
  const Animation swinging = swinging_by(flying, {3000.0f, -700.0f, 120.0f});
  for (const std::uint32_t count : {2u, 4u, 8u, kAutoSubIntervals}) {
    SCOPED_TRACE(count);
    expect_own_time_rays_match_brute_force(soup, global_config(count), 3000, 0.1);
    expect_own_time_rays_match_brute_force(soup, sah_config(0, count), 3000, 0.1);
    for (const Animation* animation : {&flying, &swinging}) {
      expect_own_time_rays_match_brute_force(*animation, global_config(count), 3000, 0.03);
      expect_own_time_rays_match_brute_force(*animation, sah_config(0, count), 3000, 0.03);
      expect_own_time_rays_match_brute_force(*animation, sah_config(3, count), 3000, 0.03);
    }
  }
  // Every tree strategy, each prepared at a frame time (auto and its pair trees included).
  test::expect_tree_strategies_match_reference(flying, {0.0f, 0.25f, 0.6f, 1.0f, 1.875f}, 2000,
                                               0.05f, global_config(4));
}

/// Vertices of the triangles under node `index` (positions: the mesh at the nodes' time) that
/// lie outside `region`, the root box cut by the blended planes above the node.
std::size_t vertices_outside(const BlendedPlaneNodes& nodes, std::span<const Face> faces,
                             std::span<const Vec3> positions, std::uint32_t index,
                             const BBox& region) {
  const BihNode node = nodes.node(index);
  if (node.is_leaf()) {
    std::size_t outside = 0;
    for (std::uint32_t slot = node.first_prim(); slot < node.first_prim() + node.prim_count();
         ++slot)
      for (const std::uint32_t v : faces[nodes.tree.prim_ids[slot]])
        outside += !region.contains(positions[v]);
    return outside;
  }
  BBox left = region, right = region;
  left.max[node.axis()] = std::min(left.max[node.axis()], node.clip_left());
  right.min[node.axis()] = std::max(right.min[node.axis()], node.clip_right());
  std::size_t outside = 0;
  if (!node.is_cut() || node.kept_child() == node.left_child())
    outside += vertices_outside(nodes, faces, positions, node.left_child(), left);
  if (!node.is_cut() || node.kept_child() == node.right_child())
    outside += vertices_outside(nodes, faces, positions, node.right_child(), right);
  return outside;
}

TEST(SubIntervals, BlendedPlanesBoundTheTracedVerticesAtEveryTime) {
  // What exactness rests on, checked directly: at any time, every vertex as a leaf blends it
  // lies inside the box and the planes, blended to that time, of every node above it. The
  // triangles swing through the origin from 3000 away, where a blend's rounding is far larger
  // than the coordinates of the sub-interval ends near the middle of the pair.
  const Animation swinging =
      swinging_by(test::make_flying_triangles(1500, 2, 1.5f, 8), {3000.0f, -700.0f, 120.0f});
  std::vector<float> times;
  for (int i = 0; i <= 64; ++i) {
    const float t = float(i) / 64.0f;
    for (const float near : {std::nextafter(t, -1.0f), t, std::nextafter(t, 2.0f)})
      if (near >= 0.0f && near <= 1.0f) times.push_back(near);
  }
  std::vector<Vec3> positions(swinging.vertex_count());
  for (const std::uint32_t count : {1u, 2u, 4u, 8u})
    for (const BihConfig& config : {global_config(count), sah_config(3, count)}) {
      const PrecomputedStrategy trees(swinging, config);
      std::size_t outside = 0;
      for (const float t : times) {
        swinging.blend_positions(t, positions);
        const BlendedPlaneNodes nodes = trees.nodes_at({0, t});
        outside += vertices_outside(nodes, swinging.faces(), positions, 0, nodes.tree.bounds);
      }
      EXPECT_EQ(outside, 0u) << count << " sub-intervals";
    }
}

TEST(SubIntervals, LowerTheCostWhereTrianglesMoveFar) {
  const Animation flying = test::make_flying_triangles(4000, 2, 2.0f, 9);
  double previous = time_averaged_sah_cost(PrecomputedStrategy(flying, sah_config(0)), kEighths);
  for (const std::uint32_t count : {2u, 4u, 8u}) {
    const double cost =
        time_averaged_sah_cost(PrecomputedStrategy(flying, sah_config(0, count)), kEighths);
    EXPECT_LT(cost, 0.9 * previous) << count << " sub-intervals";
    previous = cost;
  }
}

TEST(SubIntervals, AutoDoublesTheTreesOnlyWhileThatPays) {
  EXPECT_TRUE(doubling_sub_intervals_pays(100.0, 89.0));
  EXPECT_FALSE(doubling_sub_intervals_pays(100.0, 91.0));
  // Triangles flying apart in all directions: their trees' planes, blended between far ends,
  // bound far more than the triangles at any one time.
  const Animation flying = test::make_flying_triangles(2000, 2, 2.0f, 9);
  EXPECT_GT(PrecomputedStrategy(flying, global_config(kAutoSubIntervals)).sub_intervals(0), 1u);
  // Vertices that barely move: more trees would cost about the same.
  const Animation trembling = test::make_triangle_soup(2000, 2, 0.01f, 3);
  for (const BihConfig& config :
       {global_config(kAutoSubIntervals), sah_config(0, kAutoSubIntervals)})
    EXPECT_EQ(PrecomputedStrategy(trembling, config).sub_intervals(0), 1u);
}

TEST(SubIntervals, OtherCountsAreRefused) {
  const Animation soup = test::make_triangle_soup(50, 2, 0.1f, 3);
  for (const std::uint32_t count : {3u, 6u, 16u}) {
    const auto made = make_strategy("precomputed", soup, global_config(count));
    ASSERT_FALSE(made);
    EXPECT_NE(made.error().message.find("sub-intervals"), std::string::npos);
  }
}

}  // namespace
}  // namespace bihrt
