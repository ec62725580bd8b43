// Making a strategy by the name the command line uses.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

/// The names make_strategy() knows, in the order tables list them.
std::span<const std::string_view> strategy_names();

/// A strategy over `animation`, which must outlive it. Not yet prepared for any time: call
/// prepare(T) before tracing. An unknown name is an error listing the known ones.
Result<std::unique_ptr<Strategy>> make_strategy(std::string_view name, const Animation& animation);

}  // namespace bihrt
