// Every BIH strategy against the brute-force reference on every built-in animation: 50,000
// rays per animation (camera-like rays from outside, rays starting inside the bounds, rays aimed
// exactly at vertices and edge midpoints, axis-parallel rays) spread over five times T.
#include <gtest/gtest.h>

#include "bihrt/builtin/builtin_animations.hpp"
#include "strategy_checks.hpp"

namespace bihrt {
namespace {

class BuiltinStrategies : public testing::TestWithParam<const char*> {};

TEST_P(BuiltinStrategies, EveryStrategyGivesTheBruteForceHits) {
  auto made = make_builtin_animation(GetParam());
  ASSERT_TRUE(made) << made.error().message;
  const Animation& animation = *made;
  const float last = animation.duration();
  test::expect_tree_strategies_match_reference(
      animation, {0.0f, 0.37f * last, 0.5f * last + 0.5f, 0.81f * last, last}, 10000, 0.2f);
}

INSTANTIATE_TEST_SUITE_P(All, BuiltinStrategies, testing::Values("doll", "hand", "ben", "fairy"),
                         [](const auto& param_info) { return std::string(param_info.param); });

}  // namespace
}  // namespace bihrt
