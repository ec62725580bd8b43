// Still parts apart (still_parts.hpp): which triangles are still, the moving part as an
// animation of its own, and every strategy with the still part set apart against brute force
// over the whole mesh.
#include "bihrt/still_parts.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "bihrt/brute_force.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

TEST(StillParts, TheStillTrianglesAreThoseWhoseVerticesNeverMove) {
  const Animation mixed = test::make_mostly_still(3);
  const std::size_t sphere = test::make_sphere(12, 16).triangle_count();
  const std::vector<std::uint32_t> still = still_triangles(mixed);
  ASSERT_EQ(still.size(), sphere);
  for (std::size_t i = 0; i < still.size(); ++i) EXPECT_EQ(still[i], i + 1);  // after the copy
  // One keyframe: a still mesh, which has no moving part to set apart.
  EXPECT_TRUE(still_triangles(test::make_cube(1)).empty());
  // All moving: none still.
  EXPECT_TRUE(still_triangles(test::make_cube(3, {0.5f, 0.0f, 0.0f})).empty());
}

TEST(StillParts, TheMovingPartKeepsItsTrianglesAndOnlyTheirVertices) {
  const Animation mixed = test::make_mostly_still(4);
  const std::vector<std::uint32_t> still = still_triangles(mixed);
  auto part = moving_part(mixed, still);
  ASSERT_TRUE(part) << part.error().message;
  ASSERT_EQ(part->prims.size(), mixed.triangle_count() - still.size());
  ASSERT_EQ(part->animation.triangle_count(), part->prims.size());
  EXPECT_EQ(part->animation.keyframe_count(), mixed.keyframe_count());
  EXPECT_EQ(part->animation.vertex_count(), 3 * part->prims.size());  // the soup shares none
  for (std::size_t i = 0; i < part->prims.size(); ++i) {
    const Face& mine = part->animation.faces()[i];
    const Face& theirs = mixed.faces()[part->prims[i]];
    for (std::size_t k = 0; k < mixed.keyframe_count(); ++k)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(part->animation.keyframe(k)[mine[c]], mixed.keyframe(k)[theirs[c]]);
  }
  std::vector<std::uint32_t> everything(mixed.triangle_count());
  for (std::uint32_t i = 0; i < everything.size(); ++i) everything[i] = i;
  EXPECT_FALSE(moving_part(mixed, everything));
}

TEST(StillParts, EveryStrategyApartGivesBruteForcesHitsOverTheWholeMesh) {
  const Animation mixed = test::make_mostly_still(4);
  BihConfig apart;
  apart.still_parts = StillParts::kApart;
  BruteForceStrategy reference(mixed);
  for (const float time : {0.0f, 1.4f, 3.0f}) {
    reference.prepare(time);
    std::vector<Ray> rays = test::make_test_rays(mixed, time, 2000, 3);
    // The ties: rays through still triangles and their moving copies, which coincide at T = 0.
    const std::vector<Ray> ties = test::make_tie_rays(mixed);
    rays.insert(rays.end(), ties.begin(), ties.end());
    const test::Answers want = test::answers_of(reference, rays);
    std::size_t hits = 0;
    for (const Hit& hit : want.hits) hits += hit.found();
    ASSERT_GT(hits, rays.size() / 10);
    for (const std::string_view name : test::kTreeStrategies) {
      auto strategy = make_strategy(name, mixed, apart);
      ASSERT_TRUE(strategy) << name;
      ASSERT_NE(dynamic_cast<const StillPartsApartStrategy*>(strategy->get()), nullptr) << name;
      (*strategy)->prepare(time);
      std::string first;
      EXPECT_EQ(test::count_differences_from(**strategy, want, rays, first), 0u)
          << name << " at T=" << time << ": " << first;
    }
  }
}

TEST(StillParts, AStrategyWithoutPacketsOverTheMovingPartTracesThemOneAfterTheOther) {
  // Brute force keeps Strategy's own intersect_batch_with: the still tree's batch, then its
  // own, each ray shortened to its still hit.
  const Animation mixed = test::make_mostly_still(4);
  const std::vector<std::uint32_t> still = still_triangles(mixed);
  auto part = moving_part(mixed, still);
  ASSERT_TRUE(part) << part.error().message;
  auto moving = std::make_unique<MovingPart>(std::move(part).value());
  auto inner = std::make_unique<BruteForceStrategy>(moving->animation);
  StillPartsApartStrategy apart(mixed, still, std::move(moving), std::move(inner), BihConfig{});
  BruteForceStrategy reference(mixed);
  for (const float time : {0.0f, 2.5f}) {
    reference.prepare(time);
    apart.prepare(time);
    std::vector<Ray> rays = test::make_test_rays(mixed, time, 1000, 17);
    const std::vector<Ray> ties = test::make_tie_rays(mixed);
    rays.insert(rays.end(), ties.begin(), ties.end());
    std::string first;
    EXPECT_EQ(test::count_differences_from(apart, test::answers_of(reference, rays), rays, first),
              0u)
        << "at T=" << time << ": " << first;
  }
}

TEST(StillParts, RaysAtTheirOwnTimesSeeBothParts) {
  const Animation mixed = test::make_mostly_still(4);
  BihConfig apart;
  apart.still_parts = StillParts::kApart;
  std::vector<Ray> rays = test::make_test_rays(mixed, 1.0f, 1500, 9);
  const std::vector<float> times = test::make_mixed_times(mixed, rays.size(), 4);
  for (std::size_t i = 0; i < rays.size(); ++i) rays[i].time = times[i];
  BruteForceStrategy reference(mixed);
  reference.prepare(0.0f);
  const test::Answers want = test::answers_of(reference, rays);
  for (const std::string_view name : {"precomputed", "precomputed-sah"}) {
    auto strategy = make_strategy(name, mixed, apart);
    ASSERT_TRUE(strategy);
    (*strategy)->prepare(0.0f);
    EXPECT_TRUE((*strategy)->traces_own_time());
    std::string first;
    EXPECT_EQ(test::count_differences_from(**strategy, want, rays, first), 0u)
        << name << ": " << first;
  }
}

TEST(StillParts, AutoSetsApartOnlyAMostlyStillMeshAndTheFrameRebuildsOnlyWhatMoves) {
  const Animation mixed = test::make_mostly_still(3);  // the sphere still, 62 triangles moving
  const Animation moving = test::make_triangle_soup(200, 3, 0.3f, 5);
  auto apart = make_strategy("eager", mixed);
  BihConfig whole;
  whole.still_parts = StillParts::kTogether;
  auto together = make_strategy("eager", mixed, whole);
  auto all_moving = make_strategy("eager", moving);
  ASSERT_TRUE(apart && together && all_moving);
  EXPECT_NE(dynamic_cast<const StillPartsApartStrategy*>(apart->get()), nullptr);
  EXPECT_EQ(dynamic_cast<const StillPartsApartStrategy*>(together->get()), nullptr);
  EXPECT_EQ(dynamic_cast<const StillPartsApartStrategy*>(all_moving->get()), nullptr);
  EXPECT_EQ((*apart)->name(), "eager");
  (*apart)->prepare(1.5f);
  (*together)->prepare(1.5f);
  // Each frame builds a tree over the moving triangles alone.
  EXPECT_EQ((*apart)->frame_counters().prims_total,
            mixed.triangle_count() - still_triangles(mixed).size());
  EXPECT_LT((*apart)->frame_counters().nodes_built, (*together)->frame_counters().nodes_built);
}

}  // namespace
}  // namespace bihrt
