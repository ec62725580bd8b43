// bihrt stats ANIM --strategy S [--time T]: the shape, size, build time and estimated quality
// (SAH cost) of the tree a strategy uses at time T, to compare strategies and heuristics.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "animation_options.hpp"
#include "bihrt/auto_strategy.hpp"
#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/io/animation_source.hpp"
#include "cli.hpp"
#include "strategy_options.hpp"

namespace bihrt::cli {

namespace {

struct StatsOptions {
  std::string animation;
  LoadOptions load;
  StrategyOptions strategy;
  float time = 0.0f;
  int repeats = 5;
  bool json = false;
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// Median milliseconds of prepare(T), which is the per-frame build for eager and lazy.
double median_prepare_ms(Strategy& strategy, float time, int repeats) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    strategy.prepare(time);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
  }
  return median(ms);
}

void run_stats(const StatsOptions& options) {
  const LoadedAnimation loaded = take(load_animation(options.animation, options.load));
  const Animation& animation = loaded.animation;
  check_time_in_animation(options.time, animation);
  // Stats describe one tree over the whole mesh: a still part set apart would make two.
  BihConfig config = options.strategy.bih;
  if (config.still_parts == StillParts::kApart)
    throw UserError(
        "stats describes one tree over the whole mesh; --still-parts apart makes two "
        "(drop it, or give --still-parts together)");
  config.still_parts = StillParts::kTogether;
  auto strategy = make_any_strategy(options.strategy.strategy, animation, config);
  const double prepare_ms = median_prepare_ms(*strategy, options.time, options.repeats);
  const auto expand_start = std::chrono::steady_clock::now();
  // For auto: the tree of whichever strategy served the last of those frames.
  const Strategy& described = serving_strategy(*strategy);
  const std::optional<TreeStats> tree = bih_tree_stats(described, options.time);
  const double expand_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - expand_start)
          .count();
  if (!tree) throw UserError("strategy '" + options.strategy.strategy + "' has no BIH to describe");
  const KeyframeTime at = animation.locate(options.time);
  const bool lazy = options.strategy.strategy == "lazy";
  // Trees over the pair of T: one, or one per sub-interval.
  const auto* precomputed = dynamic_cast<const PrecomputedStrategy*>(&described);
  const std::uint32_t pair_trees = precomputed ? precomputed->sub_intervals(at.pair) : 0;

  if (options.json) {
    const nlohmann::json out = {
        {"animation", options.animation},
        {"strategy", std::string(strategy->name())},
        {"tree_of", std::string(described.name())},
        {"time", options.time},
        {"pair", at.pair},
        {"local_time", at.t},
        {"triangles", animation.triangle_count()},
        {"prepare_ms", prepare_ms},
        {"setup_ms", strategy->setup_ms()},
        {"pair_trees", pair_trees},
        {"lazy_full_expansion_ms", lazy ? expand_ms : 0.0},
        {"nodes", tree->nodes},
        {"leaves", tree->leaves},
        {"cuts", tree->cuts},
        {"max_depth", tree->max_depth},
        {"mean_leaf_depth", tree->mean_leaf_depth},
        {"mean_leaf_size", tree->mean_leaf_size},
        {"leaf_size_histogram", tree->leaf_sizes},
        {"memory_bytes", strategy->memory_bytes()},
        {"sah_cost", tree->sah_cost},
    };
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  std::printf("animation    %s: %zu triangles, %zu keyframes\n", loaded.label.c_str(),
              animation.triangle_count(), animation.keyframe_count());
  std::printf("strategy     %s (leaf size <= %u, SAH-built trees <= %u, depth <= %u)\n",
              std::string(strategy->name()).c_str(), options.strategy.bih.max_leaf_size,
              options.strategy.bih.sah_max_leaf_size, options.strategy.bih.max_depth);
  if (&described != strategy.get())
    std::printf("tree of      %s, which served the last frame\n",
                std::string(described.name()).c_str());
  std::printf("time         T = %g (keyframe pair %u, local t = %g)\n", double(options.time),
              at.pair, double(at.t));
  if (strategy->setup_ms() > 0.0)
    std::printf("setup        %.2f ms once, for all %zu keyframe pairs' trees\n",
                strategy->setup_ms(), animation.pair_count());
  if (pair_trees > 1)
    std::printf(
        "sub-intervals %u trees serve this pair; the SAH cost is per ray hitting the box "
        "of all %u\n",
        pair_trees, pair_trees);
  std::printf("prepare      %.3f ms per frame (median of %d)%s\n", prepare_ms, options.repeats,
              lazy ? ", before any ray: nodes are built as rays reach them" : "");
  if (lazy) std::printf("expand all   %.3f ms to build every node of this frame\n", expand_ms);
  std::printf(
      "nodes        %zu (%zu leaves, %zu empty-space cuts), depth max %zu, mean leaf depth %.1f\n",
      tree->nodes, tree->leaves, tree->cuts, tree->max_depth, tree->mean_leaf_depth);
  std::printf("leaf sizes   mean %.2f;", tree->mean_leaf_size);
  for (std::size_t s = 0; s < tree->leaf_sizes.size(); ++s)
    if (tree->leaf_sizes[s] > 0)
      std::printf(" %s%zu:%zu", s + 1 == tree->leaf_sizes.size() ? ">=" : "", s,
                  tree->leaf_sizes[s]);
  std::printf("\n");
  std::printf("memory       %.2f MB%s\n", double(strategy->memory_bytes()) / 1e6,
              strategy->setup_ms() > 0.0 ? " (all trees)" : "");
  // Lower is better: expected node steps plus triangle tests per ray hitting the root box.
  std::printf("SAH cost     %.2f (traversal step 1, triangle test 1)\n", tree->sah_cost);
}

void add_stats(CLI::App& app) {
  auto options = std::make_shared<StatsOptions>();
  CLI::App* command = app.add_subcommand(
      "stats",
      "Describe the BIH a strategy uses at one time: nodes, depth, leaf-size histogram, memory, "
      "build time, and its SAH cost estimate (lower traces faster), to compare strategies");
  command->add_option("animation", options->animation, kAnimationHelp)->required();
  add_load_options(*command, options->load);
  add_strategy_options(*command, options->strategy);
  command->add_option("-t,--time", options->time, "Animation time in keyframes, in [0, K-1]")
      ->capture_default_str();
  command->add_option("--repeats", options->repeats, "Builds timed; the median is shown")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  command->add_flag("--json", options->json, "Print one JSON object instead of text");
  command->callback([options] { run_stats(*options); });
}

const CommandRegistration registration(30, add_stats);

}  // namespace

}  // namespace bihrt::cli
