// Making a strategy by the name the command line uses.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/result.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

/// The names make_strategy() knows, in the order tables list them: eager, lazy, refit (eager's
/// tree refitted per frame, rebuilt when loose), precomputed (global heuristic, as in the
/// post), precomputed-sah (binned SAH trees: built once, so worth the better build), auto
/// (eager, refit, lazy or precomputed-sah, whichever its measurements predict cheaper for the
/// next frame), brute-force (the reference).
std::span<const std::string_view> strategy_names();

/// A strategy over `animation`, which must outlive it. Not yet prepared for any time: call
/// prepare(T) before tracing. `config` tunes the BIH builds; "precomputed-sah" overrides its
/// heuristic. Errors: an unknown name (listing the known ones); a config.max_depth beyond
/// kMaxTraversalDepth (traversal.hpp).
Result<std::unique_ptr<Strategy>> make_strategy(std::string_view name, const Animation& animation,
                                                const BihConfig& config = {});

/// "a, b, c": for error messages and help texts.
std::string join_names(std::span<const std::string_view> names);

}  // namespace bihrt
