// The text forms of `bihrt bench` results: the frames-per-second table shaped like the
// precomputed-BIH post's (rows = animations, column groups = image sizes, columns =
// strategies), a detailed table of every row's figures, and JSON for scripts.
#pragma once

#include <span>
#include <string>

#include "bihrt/bench/bench_runner.hpp"

namespace bihrt {

/// Markdown: one row per scene; per image size one fps column per strategy and, when both
/// engines are present, the ratio of the best bihrt fps to the best Embree fps (rows that
/// failed their check are marked and left out of the best). Scenes, sizes and strategies
/// appear in the order of their first row.
std::string bench_fps_table(std::span<const BenchRow> rows);

/// Markdown: one line per row with build, trace and shade ms per frame, Mrays/s, nodes built
/// and triangles sorted per frame, setup ms, memory, hits, checksum and the check's outcome.
std::string bench_detail_table(std::span<const BenchRow> rows);

/// A JSON array of one object per row. The 64-bit checksum is a hex string ("0x...") because
/// JSON readers hold numbers as doubles, which would round it.
std::string bench_json(std::span<const BenchRow> rows);

/// fps with three significant digits, as the post prints it (35.2, 3.32, 0.590), and whole
/// numbers from 100 up.
std::string format_fps(double fps);

}  // namespace bihrt
