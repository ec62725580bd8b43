// The bar chart of `bihrt bench --svg`: frames per second of every row, grouped by animation
// and image size, one colour per strategy, on a log scale (the rows span four decades, from
// the fairy at 800x800 to the doll at 200x200), drawn as plain SVG text.
#pragma once

#include <span>
#include <string>

#include "bihrt/bench/bench_runner.hpp"

namespace bihrt {

/// A standalone SVG document: one <rect class="bar"> per row (height 0 for a row without fps),
/// a y axis with gridlines and labels at every decade, group labels under the bars, a legend
/// of the strategies. Rows that failed their check are outlined in red and marked with a
/// cross. `title` is printed above the plot.
std::string bench_svg(std::span<const BenchRow> rows, const std::string& title);

}  // namespace bihrt
