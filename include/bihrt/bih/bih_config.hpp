// BihConfig: the knobs of BIH construction, shared by the eager, lazy and precomputed builds.
#pragma once

#include <cstdint>

namespace bihrt {

/// How an inner node's split plane is chosen.
enum class SplitHeuristic : std::uint8_t {
  /// Wächter & Keller 2006, sec. 2.1: halve the global candidate box on its longest axis. No
  /// scoring, and built from one sort of per-triangle keys (global_grid.hpp): the right choice
  /// for trees rebuilt every frame.
  kGlobal,
  /// Binned surface area heuristic over the node's centroids (Wald 2007's binning, applied to
  /// BIH clip planes). Slower to build, cheaper to trace: for trees built once.
  kSah,
};

struct BihConfig {
  /// A node with at most this many triangles becomes a leaf.
  std::uint32_t max_leaf_size = 4;
  /// Deepest level a node may sit at; a deeper node becomes a leaf whatever its size. Bounded by
  /// the traversal stack (kMaxTraversalDepth in traversal.hpp).
  std::uint32_t max_depth = 60;
  SplitHeuristic heuristic = SplitHeuristic::kGlobal;
  /// SAH only: bins per axis.
  std::uint32_t sah_bins = 16;
  /// SAH only: cost of one traversal step relative to one triangle test.
  float sah_traversal_cost = 1.0f;
  /// Subtrees with more triangles than this are built as parallel tasks.
  std::uint32_t parallel_threshold = 8192;
};

}  // namespace bihrt
