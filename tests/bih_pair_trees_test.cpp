// Better keyframe-pair trees: the temporal SAH (temporal_sah.hpp) gives the hits of brute force
// at every time of a pair, and a cheaper tree over the pair's times where the motion is large.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/brute_force.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

BihConfig sah_config(std::uint32_t temporal_sah_samples) {
  BihConfig config;
  config.heuristic = SplitHeuristic::kSah;
  config.temporal_sah_samples = temporal_sah_samples;
  return config;
}

/// Rays that each carry their own time: `times` (global), one ray of make_test_rays per time.
std::vector<Ray> rays_at_own_times(const Animation& animation, const std::vector<float>& times) {
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < times.size(); ++i) {
    Ray ray = test::make_test_rays(animation, times[i], 1, std::uint32_t(7 + i)).front();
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

}  // namespace
}  // namespace bihrt
