#include "bihrt/bench/bench_layout.hpp"

#include <algorithm>

namespace bihrt {

namespace {

template <class T, class Equal>
std::size_t index_of(std::vector<T>& list, const T& value, Equal equal) {
  const auto found =
      std::find_if(list.begin(), list.end(), [&](const T& item) { return equal(item, value); });
  if (found != list.end()) return std::size_t(found - list.begin());
  list.push_back(value);
  return list.size() - 1;
}

bool same_size(const BenchSize& a, const BenchSize& b) {
  return a.width == b.width && a.height == b.height;
}

}  // namespace

BenchLayout BenchLayout::of(std::span<const BenchRow> rows) {
  BenchLayout layout;
  const auto same = [](const std::string& a, const std::string& b) { return a == b; };
  struct Position {
    std::size_t scene, size, strategy;
  };
  std::vector<Position> positions;
  for (const BenchRow& row : rows)
    positions.push_back({index_of(layout.scenes, row.scene, same),
                         index_of(layout.sizes, BenchSize{row.width, row.height}, same_size),
                         index_of(layout.strategies, row.strategy, same)});
  layout.cells.assign(layout.scenes.size() * layout.sizes.size() * layout.strategies.size(),
                      nullptr);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Position& p = positions[i];
    layout.cells[(p.scene * layout.sizes.size() + p.size) * layout.strategies.size() + p.strategy] =
        &rows[i];
  }
  return layout;
}

bool BenchLayout::has_engine(std::string_view engine) const {
  return std::any_of(strategies.begin(), strategies.end(),
                     [&](const std::string& name) { return engine_of(name) == engine; });
}

std::string size_label(const BenchSize& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

}  // namespace bihrt
