// The batch calls against the single-ray calls of the scalar path, for every tree strategy and
// every instruction-set path this machine runs (simd/isa.hpp): intersect_batch() must return
// exactly, bit for bit, what intersect() returns one ray at a time with Isa::kScalar, and
// occluded_batch() exactly what occluded() does. The packet kernels are selected by
// active_isa(); this is their guard on the ray sets where packets go wrong: coherent camera
// tiles, rays of one packet pointing different ways, packets with inactive lanes (an empty
// interval, a zero direction), batch sizes that leave a partial packet, batches whose chunks are
// partly coherent and partly mixed, finite intervals, short rays around surface points (the
// any-hit stream's shared leaves), and for the keyframe-pair trees one packet whose rays carry
// different times.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/simd/isa.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

using test::kTreeStrategies;

/// A named set of rays, traced as consecutive batches of `batch` rays (the last one shorter).
struct RaySet {
  std::string name;
  std::vector<Ray> rays;
  std::size_t batch = 64;
};

/// 16x16 tiles of a camera framing the animation, in tile order, as the renderer issues them.
std::vector<Ray> camera_tiles(const Animation& animation, float time) {
  const int side = 64;
  auto camera =
      PinholeCamera::create(frame_bounds(animation.union_bounds(), 1.0f, 0.8f), side, side);
  EXPECT_TRUE(camera) << camera.error().message;
  std::vector<Ray> rays;
  for (int ty = 0; ty < side; ty += 16)
    for (int tx = 0; tx < side; tx += 16)
      for (int y = ty; y < ty + 16; ++y)
        for (int x = tx; x < tx + 16; ++x) rays.push_back(camera->primary_ray(x, y, time));
  return rays;
}

/// Rays from the box's centre region in directions whose signs change within every 16 rays:
/// one packet, many traversal orders.
std::vector<Ray> mixed_directions(const Animation& animation, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const BBox box = animation.union_bounds();
  std::vector<Ray> rays;
  for (int i = 0; i < 512; ++i) {
    Ray ray;
    ray.origin = box.center() + box.extent() * 0.3f * Vec3{unit(rng), unit(rng), unit(rng)};
    // Octant i % 8, and every fourth ray with a zero component (axis-parallel in one plane).
    const Vec3 magnitude{std::abs(unit(rng)) + 0.01f, std::abs(unit(rng)) + 0.01f,
                         std::abs(unit(rng)) + 0.01f};
    ray.direction = Vec3{i & 1 ? -magnitude.x : magnitude.x, i & 2 ? -magnitude.y : magnitude.y,
                         i & 4 ? -magnitude.z : magnitude.z};
    if (i % 4 == 3) ray.direction[i % 3] = 0.0f;
    rays.push_back(ray);
  }
  return rays;
}

/// Test rays in which some lanes have nothing to do: an empty interval (tmin > tmax), a zero
/// direction, tmin = tmax; the rest are ordinary rays that must still hit.
std::vector<Ray> partly_inactive(std::vector<Ray> rays) {
  for (std::size_t i = 0; i < rays.size(); ++i) switch (i % 7) {
      case 1:
        rays[i].tmin = 2.0f, rays[i].tmax = 1.0f;
        break;
      case 3:
        rays[i].direction = Vec3{0.0f};
        break;
      case 5:
        rays[i].tmin = rays[i].tmax = 0.5f;
        break;
      default:
        break;
    }
  return rays;
}

/// Runs of 16 coherent camera rays and 16 rays of mixed directions, alternating: one batch
/// answers some of its chunks in place and sorts the others by octant.
std::vector<Ray> coherent_and_mixed(const Animation& animation, float time) {
  const std::vector<Ray> coherent = camera_tiles(animation, time);
  const std::vector<Ray> mixed = mixed_directions(animation, 9);
  std::vector<Ray> rays;
  for (std::size_t i = 0; i + 16 <= std::min(coherent.size(), mixed.size()); i += 16) {
    rays.insert(rays.end(), coherent.begin() + std::ptrdiff_t(i),
                coherent.begin() + std::ptrdiff_t(i + 16));
    rays.insert(rays.end(), mixed.begin() + std::ptrdiff_t(i),
                mixed.begin() + std::ptrdiff_t(i + 16));
  }
  return rays;
}

/// Ambient-occlusion-like rays: from just off each surface point a camera tile hits, several
/// short rays in random directions. Many of them reach the same leaves, so the any-hit stream
/// (occlusion_stream.hpp) carries lists longer than a packet down to shared leaves, and rays
/// blocked in one subtree drop out of the lists still waiting for another.
std::vector<Ray> around_hits(const Animation& animation, float time, const Strategy& eager) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const float length = 0.15f * animation.union_bounds().diagonal();
  std::vector<Ray> rays;
  for (const Ray& camera : camera_tiles(animation, time)) {
    const Hit hit = eager.intersect(camera);
    if (!hit.found()) continue;
    const Vec3 point = camera.origin + (0.999f * hit.t) * camera.direction;
    for (int k = 0; k < 4; ++k) {
      const Vec3 direction{unit(rng), unit(rng), unit(rng)};
      if (dot(direction, direction) == 0.0f) continue;
      rays.push_back(
          Ray{point, direction, 0.0f, length / std::sqrt(dot(direction, direction)), time});
    }
  }
  return rays;
}

std::vector<RaySet> ray_sets(const Animation& animation, float time) {
  std::vector<RaySet> sets;
  sets.push_back({"camera tiles", camera_tiles(animation, time), 256});
  sets.push_back({"test rays", test::make_test_rays(animation, time, 1500, 5), 64});
  sets.push_back({"mixed directions", mixed_directions(animation, 8), 16});
  sets.push_back({"coherent and mixed chunks", coherent_and_mixed(animation, time), 96});
  sets.push_back(
      {"partly inactive", partly_inactive(test::make_test_rays(animation, time, 700, 6)), 32});
  for (const std::size_t odd : {1u, 7u, 17u, 37u})
    sets.push_back({"batches of " + std::to_string(odd),
                    test::make_test_rays(animation, time, 37 * 9, std::uint32_t(odd)), odd});
  // Finite intervals around the whole rays' hits, as shadow and occlusion rays have them.
  std::vector<Ray> whole = test::make_test_rays(animation, time, 300, 12);
  auto eager = make_strategy("eager", animation);
  EXPECT_TRUE(eager);
  (*eager)->prepare(time);
  std::vector<Hit> hits;
  for (const Ray& ray : whole) hits.push_back((*eager)->intersect(ray));
  sets.push_back({"finite intervals", test::make_interval_rays(whole, hits, 4), 48});
  sets.push_back({"around hits", around_hits(animation, time, **eager), 1024});
  return sets;
}

/// Rays with their own times, mixed within every packet and across keyframe pairs.
RaySet own_times(const Animation& animation) {
  const auto times = test::make_mixed_times(animation, 16 * 40, 21);
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < times.size(); ++i) {
    Ray ray = test::make_test_rays(animation, times[i], 1, std::uint32_t(100 + i)).front();
    ray.time = times[i];
    rays.push_back(ray);
  }
  return {"own times", rays, 37};
}

/// Traces `set` in batches on the active path and expects the scalar single-ray answers.
void expect_batches_match(const Strategy& strategy, const RaySet& set,
                          const std::vector<Hit>& want_hits,
                          const std::vector<std::uint8_t>& want_occluded) {
  std::vector<Hit> hits(set.rays.size());
  // Garbage where a batch call must write, so that a lane left unwritten shows.
  std::vector<std::uint8_t> occluded(set.rays.size(), 7);
  std::fill(hits.begin(), hits.end(), Hit{-1.0f, 12345u, -1.0f, -1.0f});
  const std::span<const Ray> rays(set.rays);
  for (std::size_t first = 0; first < rays.size(); first += set.batch) {
    const std::size_t count = std::min(set.batch, rays.size() - first);
    strategy.intersect_batch(rays.subspan(first, count), std::span(hits).subspan(first, count));
    strategy.occluded_batch(rays.subspan(first, count), std::span(occluded).subspan(first, count));
  }
  std::size_t differing = 0;
  std::string first;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const bool same = test::same_bits(hits[i], want_hits[i]) && occluded[i] == want_occluded[i];
    if (!same && differing++ == 0)
      first = "ray " + std::to_string(i) + " " + test::describe_ray(rays[i]) + ": batch " +
              test::describe_hit(hits[i]) + " occluded " + std::to_string(occluded[i]) +
              ", single " + test::describe_hit(want_hits[i]) + " occluded " +
              std::to_string(want_occluded[i]);
  }
  EXPECT_EQ(differing, 0u) << first;
}

void expect_every_path_matches_scalar(const Strategy& strategy, const std::vector<RaySet>& sets) {
  for (const RaySet& set : sets) {
    std::vector<Hit> want_hits;
    std::vector<std::uint8_t> want_occluded;
    {
      const ScopedIsa scalar(Isa::kScalar);
      for (const Ray& ray : set.rays) {
        want_hits.push_back(strategy.intersect(ray));
        want_occluded.push_back(strategy.occluded(ray) ? 1 : 0);
      }
    }
    std::size_t hit_count = 0;
    for (const Hit& hit : want_hits) hit_count += hit.found();
    EXPECT_GT(hit_count, set.rays.size() / 20) << set.name << ": too few hits to mean anything";
    for (const Isa isa : supported_isas()) {
      SCOPED_TRACE(std::string(strategy.name()) + ", " + set.name + ", " +
                   std::string(isa_name(isa)));
      const ScopedIsa path(isa);
      expect_batches_match(strategy, set, want_hits, want_occluded);
    }
  }
}

TEST(BatchAgreement, ScalarIsAlwaysAPath) {
  const auto isas = supported_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), Isa::kScalar);
  const ScopedIsa scalar(Isa::kScalar);
  EXPECT_EQ(active_isa(), Isa::kScalar);
}

TEST(BatchAgreement, EveryTreeStrategyOnEveryPathGivesTheScalarAnswers) {
  auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll) << doll.error().message;
  const Animation soup = test::make_triangle_soup(3000, 3, 0.2f, 31);
  for (const Animation* animation : {static_cast<const Animation*>(&*doll), &soup}) {
    const float time = 0.4f * animation->duration();
    const auto sets = ray_sets(*animation, time);
    for (std::string_view name : kTreeStrategies) {
      auto strategy = make_strategy(name, *animation);
      ASSERT_TRUE(strategy) << strategy.error().message;
      (*strategy)->prepare(time);
      expect_every_path_matches_scalar(**strategy, sets);
    }
  }
}

TEST(BatchAgreement, LeavesOfManyTrianglesOnEveryPathGiveTheScalarAnswers) {
  // Where few lanes of a packet reach a leaf of many triangles, the any-hit kernel tests each
  // of those rays against the leaf's triangles a lane each, in chunks of the lane width: leaves
  // of up to 24 triangles take two or three chunks on every path.
  const Animation soup = test::make_triangle_soup(3000, 3, 0.2f, 35);
  BihConfig large_leaves;
  large_leaves.max_leaf_size = 24;
  large_leaves.sah_max_leaf_size = 24;
  const float time = 0.6f * soup.duration();
  const auto sets = ray_sets(soup, time);
  for (std::string_view name : kTreeStrategies) {
    auto strategy = make_strategy(name, soup, large_leaves);
    ASSERT_TRUE(strategy) << strategy.error().message;
    (*strategy)->prepare(time);
    expect_every_path_matches_scalar(**strategy, sets);
  }
}

TEST(BatchAgreement, StillPartsApartOnEveryPathGiveTheScalarAnswers) {
  // The batches trace the still tree and the moving part's in the same packets; the single
  // rays trace them one after the other, through the strategy's own single-ray calls.
  const Animation mixed = test::make_mostly_still(4);
  BihConfig apart;
  apart.still_parts = StillParts::kApart;
  for (const float time : {0.0f, 1.7f}) {
    std::vector<RaySet> sets = ray_sets(mixed, time);
    sets.push_back({"ties between the parts", test::make_tie_rays(mixed), 40});
    for (std::string_view name : kTreeStrategies) {
      auto strategy = make_strategy(name, mixed, apart);
      ASSERT_TRUE(strategy) << strategy.error().message;
      (*strategy)->prepare(time);
      expect_every_path_matches_scalar(**strategy, sets);
    }
  }
}

TEST(BatchAgreement, KeyframePairTreesOnEveryPathWithTimesMixedInEveryPacket) {
  const Animation soup = test::make_triangle_soup(3000, 5, 0.2f, 33);
  const Animation sphere = test::make_sphere(24, 32, 1.0f, 4);
  for (const Animation* animation : {&soup, &sphere}) {
    const std::vector<RaySet> sets = {own_times(*animation)};
    for (const std::string_view name : {"precomputed", "precomputed-sah"}) {
      auto strategy = make_strategy(name, *animation);
      ASSERT_TRUE(strategy) << strategy.error().message;
      (*strategy)->prepare(1.5f);
      expect_every_path_matches_scalar(**strategy, sets);
    }
  }
}

}  // namespace
}  // namespace bihrt
