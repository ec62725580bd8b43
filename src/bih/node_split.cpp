#include "bihrt/bih/node_split.hpp"

#include "bihrt/ray.hpp"
#include "node_partition.hpp"
#include "sah_binning.hpp"

#include <algorithm>
#include <array>

namespace bihrt {

namespace detail {

/// Binned SAH (Wald 2007) over the node's centre bounds. The cost of a child is what a BIH
/// traversal pays for it: the node's region cut at that child's clip plane, times its triangle
/// count, rather than the children's object boxes a BVH would use. Returns a leaf when no split
/// beats intersecting every triangle.
NodeSplit split_sah(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config) {
  struct Bin {
    float max_hi = -kInfinity;  ///< the left clip plane if this bin ends the left side
    float min_lo = kInfinity;   ///< the right clip plane if this bin starts the right side
    std::uint32_t count = 0;
  };
  const BBox centers = detail::center_bounds(refs, task);
  float best_cost = kInfinity;
  detail::CentreBins best_bins;
  std::uint32_t best_bin = 0;
  std::array<Bin, detail::kMaxSahBins> bin;
  std::array<float, detail::kMaxSahBins> right_cost;
  for (int axis = 0; axis < 3; ++axis) {
    const detail::CentreBins bins = detail::centre_bins(centers, axis, config);
    if (bins.count == 0) continue;
    std::fill_n(bin.begin(), bins.count, Bin{});
    for (std::uint32_t i = task.begin; i < task.end; ++i) {
      Bin& b = bin[bins.bin(refs[i])];
      b.max_hi = std::max(b.max_hi, refs[i].hi[axis]);
      b.min_lo = std::min(b.min_lo, refs[i].lo[axis]);
      ++b.count;
    }
    // Sweep from the right for every right side's cost, then from the left.
    float clip = kInfinity;
    std::uint32_t count = 0;
    for (std::uint32_t b = bins.count - 1; b > 0; --b) {
      clip = std::min(clip, bin[b].min_lo);
      count += bin[b].count;
      right_cost[b] = detail::clipped_area(task.region, axis, clip, kInfinity) * float(count);
    }
    clip = -kInfinity;
    count = 0;
    for (std::uint32_t b = 1; b < bins.count; ++b) {
      clip = std::max(clip, bin[b - 1].max_hi);
      count += bin[b - 1].count;
      if (count == 0 || count == task.size()) continue;
      const float cost =
          detail::clipped_area(task.region, axis, -kInfinity, clip) * float(count) + right_cost[b];
      if (cost < best_cost) best_cost = cost, best_bins = bins, best_bin = b;
    }
  }
  if (best_bins.count == 0) return {};  // every centre coincides: no plane separates them
  if (detail::sah_keeps_leaf(best_cost, task.region.half_area(), task, config)) return {};
  return detail::partition_at_bin(refs, task, best_bins, best_bin);
}

BBox center_bounds(std::span<const PrimRef> refs, const NodeTask& task) {
  BBox centers;
  for (std::uint32_t i = task.begin; i < task.end; ++i) centers.extend(refs[i].center2());
  return centers;
}

NodeSplit partition_at_bin(std::span<PrimRef> refs, const NodeTask& task, const CentreBins& bins,
                           std::uint32_t first_right) {
  return partition(refs, task, bins.axis,
                   [&](const PrimRef& r) { return bins.bin(r) < first_right; });
}

}  // namespace detail

NodeTask root_task(std::span<const PrimRef> refs, const BBox& bounds) {
  RefsSummary summary;
  for (const PrimRef& r : refs) summary.add(r);
  return root_task(static_cast<std::uint32_t>(refs.size()), summary, bounds);
}

NodeTask root_task(std::uint32_t count, const RefsSummary& summary, const BBox& bounds) {
  NodeTask task;
  task.end = count;
  task.key_or = summary.key_or;
  task.key_and = summary.key_and;
  // The refs' box, not `bounds`, which may hold vertices no triangle uses.
  task.box = summary.box;
  task.region = bounds;
  return task;
}

NodeSplit split_node(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config,
                     const GlobalGrid& grid) {
  return detail::split_node_inline(refs, task, config, grid);
}

}  // namespace bihrt
