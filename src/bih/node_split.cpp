#include "bihrt/bih/node_split.hpp"

#include "bihrt/ray.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

namespace bihrt {

namespace {

NodeSplit leaf() {
  return NodeSplit{};
}

/// Partitions refs[task.begin, task.end) by `goes_left` and gathers what the children need:
/// the clip planes and the centre bounds of each side.
template <class GoesLeft>
NodeSplit partition(std::span<PrimRef> refs, const NodeTask& task, int axis, GoesLeft goes_left) {
  NodeSplit split;
  split.is_leaf = false;
  split.axis = axis;
  split.clip_left = -kInfinity;
  split.clip_right = kInfinity;
  BBox left_centers, right_centers;
  std::uint32_t i = task.begin, j = task.end;
  for (;;) {
    while (i < j && goes_left(refs[i])) {
      split.clip_left = std::max(split.clip_left, refs[i].hi[axis]);
      left_centers.extend(refs[i].center2());
      ++i;
    }
    while (i < j && !goes_left(refs[j - 1])) {
      split.clip_right = std::min(split.clip_right, refs[j - 1].lo[axis]);
      right_centers.extend(refs[j - 1].center2());
      --j;
    }
    if (i >= j) break;
    std::swap(refs[i], refs[j - 1]);
  }
  split.left = {task.begin, i, task.candidate2, left_centers, task.region, task.depth + 1};
  split.right = {i, task.end, task.candidate2, right_centers, task.region, task.depth + 1};
  split.left.region.max[axis] = std::min(split.left.region.max[axis], split.clip_left);
  split.right.region.min[axis] = std::max(split.right.region.min[axis], split.clip_right);
  return split;
}

bool is_point(const BBox& box) {
  return box.min == box.max;
}

/// The global heuristic (Wächter & Keller 2006, sec. 2.1): the plane halves the candidate box
/// on its longest axis. A plane that would leave a side empty is not emitted as a node; the
/// candidate box shrinks to the occupied half instead. Knowing the centre bounds makes that
/// check arithmetic, so each node is partitioned exactly once.
NodeSplit split_global(std::span<PrimRef> refs, const NodeTask& task) {
  if (is_point(task.centers2)) return leaf();
  BBox candidate = task.candidate2;
  const BBox& centers = task.centers2;
  // Each round halves one extent; float precision ends any sequence long before this.
  for (int round = 0; round < 1024; ++round) {
    const int axis = largest_axis(candidate.extent());
    const float plane = 0.5f * (candidate.min[axis] + candidate.max[axis]);
    if (!(plane > candidate.min[axis] && plane < candidate.max[axis])) return leaf();
    if (centers.max[axis] < plane) {
      candidate.max[axis] = plane;
    } else if (centers.min[axis] >= plane) {
      candidate.min[axis] = plane;
    } else {
      NodeTask shrunk = task;
      shrunk.candidate2 = candidate;
      NodeSplit split =
          partition(refs, shrunk, axis, [&](const PrimRef& r) { return r.center2(axis) < plane; });
      split.left.candidate2.max[axis] = plane;
      split.right.candidate2.min[axis] = plane;
      return split;
    }
  }
  return leaf();
}

/// Half the surface area of `region` cut to [lo, hi] along `axis` (0 if nothing is left).
float clipped_area(BBox region, int axis, float lo, float hi) {
  region.min[axis] = std::max(region.min[axis], lo);
  region.max[axis] = std::min(region.max[axis], hi);
  return region.half_area();
}

/// Binned SAH (Wald 2007) over the node's centre bounds. The cost of a child is what a BIH
/// traversal pays for it: the node's region cut at that child's clip plane, times its triangle
/// count, rather than the children's object boxes a BVH would use. Returns a leaf when no split
/// beats intersecting every triangle.
NodeSplit split_sah(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config) {
  const std::uint32_t bins = std::clamp(config.sah_bins, 2u, 64u);
  struct Bin {
    float max_hi = -kInfinity;  ///< the left clip plane if this bin ends the left side
    float min_lo = kInfinity;   ///< the right clip plane if this bin starts the right side
    std::uint32_t count = 0;
  };
  const BBox& centers = task.centers2;
  float best_cost = kInfinity;
  int best_axis = -1;
  std::uint32_t best_bin = 0;
  std::array<Bin, 64> bin;
  std::array<float, 64> right_cost;
  for (int axis = 0; axis < 3; ++axis) {
    const float lo = centers.min[axis], extent = centers.max[axis] - lo;
    if (!(extent > 0.0f)) continue;
    const float scale = float(bins) / extent;
    std::fill_n(bin.begin(), bins, Bin{});
    for (std::uint32_t i = task.begin; i < task.end; ++i) {
      Bin& b = bin[std::min(bins - 1, std::uint32_t((refs[i].center2(axis) - lo) * scale))];
      b.max_hi = std::max(b.max_hi, refs[i].hi[axis]);
      b.min_lo = std::min(b.min_lo, refs[i].lo[axis]);
      ++b.count;
    }
    // Sweep from the right for every right side's cost, then from the left.
    float clip = kInfinity;
    std::uint32_t count = 0;
    for (std::uint32_t b = bins - 1; b > 0; --b) {
      clip = std::min(clip, bin[b].min_lo);
      count += bin[b].count;
      right_cost[b] = clipped_area(task.region, axis, clip, kInfinity) * float(count);
    }
    clip = -kInfinity;
    count = 0;
    for (std::uint32_t b = 1; b < bins; ++b) {
      clip = std::max(clip, bin[b - 1].max_hi);
      count += bin[b - 1].count;
      if (count == 0 || count == task.size()) continue;
      const float cost =
          clipped_area(task.region, axis, -kInfinity, clip) * float(count) + right_cost[b];
      if (cost < best_cost) best_cost = cost, best_axis = axis, best_bin = b;
    }
  }
  if (best_axis < 0) return split_global(refs, task);
  const float area = task.region.half_area();
  const float split_cost =
      config.sah_traversal_cost + (area > 0.0f ? best_cost / area : float(task.size()));
  if (split_cost >= float(task.size()) && task.size() <= 4 * config.max_leaf_size) return leaf();
  const int axis = best_axis;
  const float lo = centers.min[axis];
  const float scale = float(bins) / (centers.max[axis] - lo);
  // Partition by the same bin function that scored the split, so both sides are non-empty.
  return partition(refs, task, axis, [&](const PrimRef& r) {
    return std::min(bins - 1, std::uint32_t((r.center2(axis) - lo) * scale)) < best_bin;
  });
}

}  // namespace

NodeTask root_task(std::span<const PrimRef> refs) {
  NodeTask task;
  task.end = static_cast<std::uint32_t>(refs.size());
  for (const PrimRef& r : refs) {
    task.candidate2.extend(r.lo * 2.0f).extend(r.hi * 2.0f);
    task.centers2.extend(r.center2());
  }
  task.region = BBox{task.candidate2.min * 0.5f, task.candidate2.max * 0.5f};
  return task;
}

NodeSplit split_node(std::span<PrimRef> refs, const NodeTask& task, const BihConfig& config) {
  if (task.size() <= config.max_leaf_size || task.depth >= config.max_depth) return leaf();
  if (config.heuristic == SplitHeuristic::kSah) return split_sah(refs, task, config);
  return split_global(refs, task);
}

}  // namespace bihrt
