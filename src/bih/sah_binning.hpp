// What the two binned-SAH splitters share: the union SAH of node_split.cpp and the temporal SAH
// of temporal_sah.cpp bin refs by the same centre function, apply the same leaf rule and
// partition at the chosen bin the same way.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/bih/prim_ref.hpp"

namespace bihrt::detail {

/// Most bins per axis a binned SAH uses (BihConfig::sah_bins is clamped to this).
inline constexpr std::uint32_t kMaxSahBins = 64;

/// Equal bins over a node's doubled centres along one axis. Scoring and partitioning both go
/// through bin(), so a split that scored both sides non-empty partitions into both.
struct CentreBins {
  int axis = 0;
  float lo = 0.0f, scale = 0.0f;
  std::uint32_t count = 0;

  std::uint32_t bin(const PrimRef& r) const {
    return std::min(count - 1, std::uint32_t((r.center2(axis) - lo) * scale));
  }
};

/// The bins of config.sah_bins over `centers` (center_bounds()) along `axis`, or nothing
/// (count 0) when the centres do not spread along it, or spread so little (a few subnormals)
/// that the bins' scale overflows: a centre at `lo` would then bin at 0 * infinity; or spread
/// to infinity (a doubled centre beyond the largest float), where the scale is 0 and the
/// infinite centre would bin at infinity * 0.
inline CentreBins centre_bins(const BBox& centers, int axis, const BihConfig& config) {
  const float lo = centers.min[axis], extent = centers.max[axis] - lo;
  if (!(extent > 0.0f) || !std::isfinite(extent)) return {};
  const std::uint32_t bins = std::clamp(config.sah_bins, 2u, kMaxSahBins);
  const float scale = float(bins) / extent;
  if (!std::isfinite(scale)) return {};
  return {axis, lo, scale, bins};
}

/// Bounds of the doubled centres of the task's refs.
BBox center_bounds(std::span<const PrimRef> refs, const NodeTask& task);

/// Half the surface area of `region` cut to [lo, hi] along `axis` (0 if nothing is left).
inline float clipped_area(BBox region, int axis, float lo, float hi) {
  region.min[axis] = std::max(region.min[axis], lo);
  region.max[axis] = std::min(region.max[axis], hi);
  return region.half_area();
}

/// Whether a node of the task's size stays a leaf rather than split at `child_cost` (the
/// children's area-weighted triangle counts) over a region of area `area`: when splitting
/// costs at least as much as testing every triangle, unless the node is far above leaf size.
inline bool sah_keeps_leaf(float child_cost, float area, const NodeTask& task,
                           const BihConfig& config) {
  const float split_cost =
      config.sah_traversal_cost + (area > 0.0f ? child_cost / area : float(task.size()));
  return split_cost >= float(task.size()) && task.size() <= 4 * config.sah_max_leaf_size;
}

/// Partitions the task's refs into those of bins below `first_right` and the rest.
NodeSplit partition_at_bin(std::span<PrimRef> refs, const NodeTask& task, const CentreBins& bins,
                           std::uint32_t first_right);

}  // namespace bihrt::detail
