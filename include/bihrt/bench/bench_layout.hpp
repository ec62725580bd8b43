// BenchLayout: the scenes, image sizes and strategies of a list of bench rows, each in the
// order of its first row, and the row of any (scene, size, strategy): the grid that the fps
// table and the bar chart are drawn on.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "bihrt/bench/bench_runner.hpp"

namespace bihrt {

struct BenchLayout {
  std::vector<std::string> scenes;
  std::vector<BenchSize> sizes;
  std::vector<std::string> strategies;
  std::vector<const BenchRow*> cells;  // scene-major, then size, then strategy; null if absent

  static BenchLayout of(std::span<const BenchRow> rows);

  /// The row of (scene, size, strategy), by index into the lists above, or nullptr.
  const BenchRow* find(std::size_t scene, std::size_t size, std::size_t strategy) const {
    return cells[(scene * sizes.size() + size) * strategies.size() + strategy];
  }
  /// True if any strategy of the layout runs on `engine` ("bihrt", "embree").
  bool has_engine(std::string_view engine) const;
};

/// "800x800".
std::string size_label(const BenchSize& size);

}  // namespace bihrt
