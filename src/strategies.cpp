#include "bihrt/strategies.hpp"

#include <string>

#include "bihrt/brute_force.hpp"

namespace bihrt {

namespace {
constexpr std::string_view kNames[] = {"brute-force"};
}  // namespace

std::span<const std::string_view> strategy_names() {
  return kNames;
}

Result<std::unique_ptr<Strategy>> make_strategy(std::string_view name, const Animation& animation) {
  if (name == "brute-force") return std::unique_ptr<Strategy>(new BruteForceStrategy(animation));
  std::string known;
  for (std::string_view n : kNames) known += (known.empty() ? "" : ", ") + std::string(n);
  return Error{"unknown strategy '" + std::string(name) + "' (known: " + known + ")"};
}

}  // namespace bihrt
