#include "strategy_checks.hpp"

#include <tbb/parallel_for.h>
#include <algorithm>
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "bihrt/brute_force.hpp"
#include "bihrt/strategies.hpp"
#include "bihrt/watertight.hpp"
#include "test_scenes.hpp"

namespace bihrt::test {

namespace {

std::string describe(std::size_t i, const Ray& ray, const Hit& got, const Hit& want) {
  return "ray " + std::to_string(i) + " " + describe_ray(ray) + ": got " + describe_hit(got) +
         ", want " + describe_hit(want);
}

}  // namespace

std::string describe_hit(const Hit& hit) {
  if (!hit.found()) return "a miss (t " + std::to_string(hit.t) + ")";
  std::ostringstream out;
  out.precision(9);
  out << "prim " << hit.prim << " t " << hit.t << " (0x" << std::hex
      << std::bit_cast<std::uint32_t>(hit.t) << std::dec << ") u " << hit.u << " v " << hit.v;
  return out.str();
}

std::string describe_ray(const Ray& ray) {
  std::ostringstream out;
  out.precision(9);
  out << "o=(" << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z << ") d=("
      << ray.direction.x << "," << ray.direction.y << "," << ray.direction.z << ") t in ("
      << ray.tmin << ", " << ray.tmax << ") time " << ray.time;
  return out.str();
}

Answers answers_of(const Strategy& reference, std::span<const Ray> rays) {
  Answers answers{std::vector<Hit>(rays.size()), std::vector<std::uint8_t>(rays.size())};
  tbb::parallel_for(std::size_t(0), rays.size(), [&](std::size_t i) {
    answers.hits[i] = reference.intersect(rays[i]);
    answers.occluded[i] = reference.occluded(rays[i]) ? 1 : 0;
  });
  return answers;
}

std::size_t count_differences_from(const Strategy& strategy, const Answers& want,
                                   std::span<const Ray> rays, std::string& first) {
  std::vector<Hit> batch(rays.size());
  std::vector<std::uint8_t> batch_occluded(rays.size(), 7);
  strategy.intersect_batch(rays, batch);
  strategy.occluded_batch(rays, batch_occluded);
  std::size_t differences = 0;
  const auto note = [&](std::size_t i, const std::string& what) {
    if (differences++ == 0)
      first = std::string(strategy.name()) + ": ray " + std::to_string(i) + " " +
              describe_ray(rays[i]) + ": " + what;
  };
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit got = strategy.intersect(rays[i]);
    const std::uint8_t got_occluded = strategy.occluded(rays[i]) ? 1 : 0;
    if (want.occluded[i] != (want.hits[i].found() ? 1 : 0))
      note(i, "the reference's own occluded() and intersect() disagree");
    else if (!same_bits(got, want.hits[i]))
      note(i, "intersect gave " + describe_hit(got) + ", want " + describe_hit(want.hits[i]));
    else if (got_occluded != want.occluded[i])
      note(i, "occluded gave " + std::to_string(got_occluded) + ", want " +
                  std::to_string(want.occluded[i]));
    else if (!same_bits(batch[i], got))
      note(i,
           "intersect_batch gave " + describe_hit(batch[i]) + ", intersect " + describe_hit(got));
    else if (batch_occluded[i] != got_occluded)
      note(i, "occluded_batch gave " + std::to_string(batch_occluded[i]));
  }
  return differences;
}

std::vector<Hit> reference_hits(const Animation& animation, float time,
                                const std::vector<Ray>& rays) {
  std::vector<Vec3> positions(animation.vertex_count());
  animation.blend_positions(time, positions);
  std::vector<Hit> hits(rays.size());
  tbb::parallel_for(std::size_t(0), rays.size(), [&](std::size_t i) {
    hits[i] = intersect_brute_force(animation.faces(), positions, rays[i]);
  });
  return hits;
}

Agreement compare_hits(const Animation& animation, float time, const Strategy& strategy,
                       const std::vector<Ray>& rays, const std::vector<Hit>& expected) {
  std::vector<Vec3> positions(animation.vertex_count());
  animation.blend_positions(time, positions);
  Agreement a;
  a.rays = rays.size();
  const auto note = [&](std::size_t& counter, std::size_t i, const Hit& got) {
    if (counter++ == 0 && a.first_failure.empty())
      a.first_failure = describe(i, rays[i], got, expected[i]);
  };
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit got = strategy.intersect(rays[i]);
    const Hit& want = expected[i];
    a.hits += want.found();
    if (strategy.occluded(rays[i]) != want.found()) note(a.occluded_mismatch, i, got);
    if (got.found() != want.found()) {
      note(a.hit_miss_mismatch, i, got);
      continue;
    }
    if (!want.found()) continue;
    if (got.prim == want.prim) {
      if (!same_bits(got, want)) note(a.t_mismatch, i, got);
      continue;
    }
    // A tie: the other triangle must be hit, alone, at the reference's distance.
    const Face& f = animation.faces()[got.prim];
    TriangleHit alone;
    const bool tie =
        got.t == want.t &&
        intersect_triangle(make_watertight_ray(rays[i]), positions[f[0]], positions[f[1]],
                           positions[f[2]], rays[i].tmin, rays[i].tmax, alone) &&
        alone.t == want.t;
    if (!tie)
      note(a.prim_mismatch, i, got);
    else if (a.tie_differences++ == 0)
      a.first_tie = describe(i, rays[i], got, want);
  }
  return a;
}

void expect_tree_strategies_match_reference(const Animation& animation,
                                            const std::vector<float>& times,
                                            std::size_t rays_per_time, float min_hit_fraction,
                                            const BihConfig& config) {
  std::vector<std::unique_ptr<Strategy>> strategies;
  for (std::string_view name : kTreeStrategies) {
    auto made = make_strategy(name, animation, config);
    ASSERT_TRUE(made) << made.error().message;
    strategies.push_back(std::move(made).value());
  }
  std::uint32_t seed = 1;
  for (float time : times) {
    const auto rays = make_test_rays(animation, time, rays_per_time, seed++);
    const auto expected = reference_hits(animation, time, rays);
    for (auto& strategy : strategies) {
      strategy->prepare(time);
      const Agreement a = compare_hits(animation, time, *strategy, rays, expected);
      EXPECT_TRUE(a.perfect()) << strategy->name() << " at T=" << time << ": "
                               << a.hit_miss_mismatch << " hit/miss, " << a.t_mismatch << " t, "
                               << a.prim_mismatch << " prim, " << a.occluded_mismatch
                               << " occluded mismatches of " << a.rays
                               << "; first: " << a.first_failure;
      // Ties go to the lowest triangle index in every tree, as in the reference.
      EXPECT_EQ(a.tie_differences, 0u)
          << strategy->name() << " at T=" << time << ": " << a.first_tie;
      EXPECT_GE(float(a.hits), min_hit_fraction * float(rays_per_time))
          << "too few hits to be a meaningful test";
    }
  }
}

std::vector<Ray> make_z_grid_rays(const Animation& animation, std::size_t side) {
  const BBox box = animation.union_bounds();
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < side; ++i)
    for (std::size_t j = 0; j < side; ++j) {
      const float x = box.min.x + (box.max.x - box.min.x) * (float(i) + 0.5f) / float(side);
      const float y = box.min.y + (box.max.y - box.min.y) * (float(j) + 0.5f) / float(side);
      rays.push_back({{x, y, box.max.z + 1.0f}, {0, 0, -1}});
      rays.push_back({{x, y, box.min.z - 1.0f}, {0, 0, 1}});
    }
  return rays;
}

std::size_t expect_tree_strategies_answer_as_brute_force(const Animation& animation, float time,
                                                         std::span<const Ray> rays) {
  BruteForceStrategy reference(animation);
  reference.prepare(time);
  const Answers want = answers_of(reference, rays);
  for (std::string_view name : kTreeStrategies) {
    auto made = make_strategy(name, animation);
    EXPECT_TRUE(made) << name;
    if (!made) continue;
    (*made)->prepare(time);
    std::string first;
    EXPECT_EQ(count_differences_from(**made, want, rays, first), 0u)
        << name << " at T=" << time << ": " << first;
  }
  return std::size_t(
      std::count_if(want.hits.begin(), want.hits.end(), [](const Hit& h) { return h.found(); }));
}

}  // namespace bihrt::test
