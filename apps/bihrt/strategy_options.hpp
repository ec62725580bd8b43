// The options every command that traces shares: which strategy, and how its trees are built.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt::cli {

struct StrategyOptions {
  std::string strategy = "eager";
  BihConfig bih;
};

/// Names accepted by --strategy: bihrt's, then Embree's when built with it.
std::vector<std::string> all_strategy_names();

/// Adds --leaf-size, --max-depth (and, with `with_strategy`, --strategy) to a command.
void add_strategy_options(CLI::App& command, StrategyOptions& options, bool with_strategy = true);

/// Throws a UserError unless `time` (the --time option) lies in [0, K-1]; NaN fails too.
void check_time_in_animation(float time, const Animation& animation);

/// Whether strategy `name` traces each ray at its own time (Strategy::traces_own_time), as
/// motion blur needs: asked of one made over a one-triangle mesh.
bool traces_own_time(const std::string& name);

/// "precomputed, precomputed-sah, ...": the strategies for which traces_own_time() holds.
std::string own_time_strategy_names();

/// Throws a UserError unless --shutter is a finite time >= 0 and --spp within the renderer's
/// limits (RenderOptions::shutter, samples).
void check_motion_blur_options(float shutter, int samples);

/// Makes the strategy `name` over `animation`; an unknown name or a failure is a UserError.
std::unique_ptr<Strategy> make_any_strategy(const std::string& name, const Animation& animation,
                                            const BihConfig& config);

}  // namespace bihrt::cli
