#include "bihrt/strategies.hpp"

#include <string>

#include "bihrt/auto_strategy.hpp"
#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/bih/sub_intervals.hpp"
#include "bihrt/bih/temporal_sah.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/brute_force.hpp"
#include "bihrt/still_parts.hpp"

namespace bihrt {

namespace {
constexpr std::string_view kNames[] = {"eager",           "lazy", "refit",      "precomputed",
                                       "precomputed-sah", "auto", "brute-force"};
}  // namespace

std::span<const std::string_view> strategy_names() {
  return kNames;
}

std::string join_names(std::span<const std::string_view> names) {
  std::string joined;
  for (std::string_view n : names) joined += (joined.empty() ? "" : ", ") + std::string(n);
  return joined;
}

namespace {

/// The strategy `name` over the whole of `animation`.
Result<std::unique_ptr<Strategy>> make_whole_strategy(std::string_view name,
                                                      const Animation& animation,
                                                      const BihConfig& config) {
  std::unique_ptr<Strategy> strategy;
  if (name == "eager") {
    strategy = std::make_unique<EagerStrategy>(animation, config);
  } else if (name == "refit") {
    strategy = std::make_unique<RefitStrategy>(animation, config);
  } else if (name == "lazy") {
    strategy = std::make_unique<LazyStrategy>(animation, config);
  } else if (name == "precomputed") {
    strategy = std::make_unique<PrecomputedStrategy>(animation, config);
  } else if (name == "precomputed-sah") {
    BihConfig sah = config;
    sah.heuristic = SplitHeuristic::kSah;
    strategy = std::make_unique<PrecomputedStrategy>(animation, sah);
  } else if (name == "auto") {
    strategy = std::make_unique<AutoStrategy>(animation, config);
  } else if (name == "brute-force") {
    strategy = std::make_unique<BruteForceStrategy>(animation);
  } else {
    return Error{"unknown strategy '" + std::string(name) + "' (known: " + join_names(kNames) +
                 ")"};
  }
  return strategy;
}

bool sets_still_part_apart(const BihConfig& config, std::size_t still, std::size_t triangles) {
  if (still == 0 || still == triangles) return false;  // nothing still, or nothing moves
  switch (config.still_parts) {
    case StillParts::kTogether:
      return false;
    case StillParts::kApart:
      return true;
    case StillParts::kAuto:
      break;
  }
  return double(still) >= kMinStillFraction * double(triangles);
}

}  // namespace

Result<std::unique_ptr<Strategy>> make_strategy(std::string_view name, const Animation& animation,
                                                const BihConfig& config) {
  // Traversal keeps one stack entry per level of the tree it descends (traversal.hpp): a tree
  // deeper than its stack would overflow it on the first ray that reaches the bottom.
  if (config.max_depth > kMaxTraversalDepth)
    return Error{"BIH max_depth " + std::to_string(config.max_depth) +
                 " is deeper than the traversal stack (at most " +
                 std::to_string(kMaxTraversalDepth) + ")"};
  if (config.temporal_sah_samples > kMaxTemporalSahSamples)
    return Error{"temporal SAH over " + std::to_string(config.temporal_sah_samples) +
                 " times: at most " + std::to_string(kMaxTemporalSahSamples)};
  if (config.sub_intervals != kAutoSubIntervals && !valid_sub_interval_count(config.sub_intervals))
    return Error{std::to_string(config.sub_intervals) +
                 " sub-intervals per keyframe pair: 1, 2, 4 or 8, or auto"};
  // The reference stays a plain loop over the whole mesh.
  if (name == "brute-force" || config.still_parts == StillParts::kTogether)
    return make_whole_strategy(name, animation, config);
  const std::vector<std::uint32_t> still = still_triangles(animation);
  if (!sets_still_part_apart(config, still.size(), animation.triangle_count()))
    return make_whole_strategy(name, animation, config);
  auto moving = moving_part(animation, still);
  if (!moving) return moving.error();
  auto part = std::make_unique<MovingPart>(std::move(moving).value());
  auto inner = make_whole_strategy(name, part->animation, config);
  if (!inner) return inner.error();
  return std::unique_ptr<Strategy>(std::make_unique<StillPartsApartStrategy>(
      animation, still, std::move(part), std::move(inner).value(), config));
}

}  // namespace bihrt
