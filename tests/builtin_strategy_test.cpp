// Every BIH strategy against the brute-force reference on every built-in animation: 50,000
// rays per animation (camera-like rays from outside, rays starting inside the bounds, rays aimed
// exactly at vertices and edge midpoints, axis-parallel rays) spread over five times T.
#include <gtest/gtest.h>

#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

class BuiltinStrategies : public testing::TestWithParam<const char*> {};

TEST_P(BuiltinStrategies, EveryStrategyGivesTheBruteForceHits) {
  auto made = make_builtin_animation(GetParam());
  ASSERT_TRUE(made) << made.error().message;
  const Animation& animation = *made;
  constexpr std::size_t kRaysPerTime = 10000;
  const float last = animation.duration();
  const float times[] = {0.0f, 0.37f * last, 0.5f * last + 0.5f, 0.81f * last, last};
  std::vector<std::unique_ptr<Strategy>> strategies;
  for (std::string_view name : {"eager", "lazy", "precomputed", "precomputed-sah"})
    strategies.push_back(std::move(make_strategy(name, animation)).value());
  std::uint32_t seed = 17;
  for (float time : times) {
    const auto rays = test::make_test_rays(animation, time, kRaysPerTime, seed++);
    const auto expected = test::reference_hits(animation, time, rays);
    for (auto& strategy : strategies) {
      strategy->prepare(time);
      const test::Agreement a = test::compare_hits(animation, time, *strategy, rays, expected);
      EXPECT_TRUE(a.perfect()) << strategy->name() << " at T=" << time << ": "
                               << a.hit_miss_mismatch << " hit/miss, " << a.t_mismatch << " t, "
                               << a.prim_mismatch << " prim, " << a.occluded_mismatch
                               << " occluded; first: " << a.first_failure;
      EXPECT_EQ(a.tie_differences, 0u)
          << strategy->name() << " at T=" << time << ": " << a.first_tie;
      EXPECT_GT(a.hits, kRaysPerTime / 5);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(All, BuiltinStrategies, testing::Values("doll", "hand", "ben", "fairy"),
                         [](const auto& param_info) { return std::string(param_info.param); });

}  // namespace
}  // namespace bihrt
