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

/// Partitions refs[task.begin, task.end) by `goes_left(doubled centre along kAxis)` and
/// gathers the clip planes. The axis is a template parameter so that the loop, the hot spot of
/// every rebuild, reads one float per ref at a fixed offset.
template <int kAxis, class GoesLeft>
NodeSplit partition_on_axis(std::span<PrimRef> refs, const NodeTask& task, GoesLeft goes_left) {
  float clip_left = -kInfinity, clip_right = kInfinity;
  PrimRef* i = refs.data() + task.begin;
  PrimRef* j = refs.data() + task.end;
  for (;;) {
    while (i < j && goes_left(i->lo.template get<kAxis>() + i->hi.template get<kAxis>())) {
      clip_left = std::max(clip_left, i->hi.template get<kAxis>());
      ++i;
    }
    while (i < j &&
           !goes_left((j - 1)->lo.template get<kAxis>() + (j - 1)->hi.template get<kAxis>())) {
      clip_right = std::min(clip_right, (j - 1)->lo.template get<kAxis>());
      --j;
    }
    if (i >= j) break;
    std::swap(*i, *(j - 1));
  }
  const auto middle = static_cast<std::uint32_t>(i - refs.data());
  NodeSplit split;
  if (middle == task.begin || middle == task.end) return split;  // one side empty: no split
  split.is_leaf = false;
  split.axis = kAxis;
  split.clip_left = clip_left;
  split.clip_right = clip_right;
  split.left = {task.begin, middle, task.candidate2, task.region, task.depth + 1};
  split.right = {middle, task.end, task.candidate2, task.region, task.depth + 1};
  split.left.region.max[kAxis] = std::min(split.left.region.max[kAxis], clip_left);
  split.right.region.min[kAxis] = std::max(split.right.region.min[kAxis], clip_right);
  return split;
}

/// partition_on_axis for an axis known at run time. A result with is_leaf set means every ref
/// went to one side (and the range is unchanged).
template <class GoesLeft>
NodeSplit partition(std::span<PrimRef> refs, const NodeTask& task, int axis, GoesLeft goes_left) {
  switch (axis) {
    case 0:
      return partition_on_axis<0>(refs, task, goes_left);
    case 1:
      return partition_on_axis<1>(refs, task, goes_left);
    default:
      return partition_on_axis<2>(refs, task, goes_left);
  }
}

/// Bounds of the doubled centres of the task's refs.
BBox center_bounds(std::span<const PrimRef> refs, const NodeTask& task) {
  BBox centers;
  for (std::uint32_t i = task.begin; i < task.end; ++i) centers.extend(refs[i].center2());
  return centers;
}

bool is_point(const BBox& box) {
  return box.min == box.max;
}

/// The plane halving the candidate box on its longest axis.
struct GlobalPlane {
  int axis;
  float plane;
};
GlobalPlane halve(const BBox& candidate) {
  const int axis = largest_axis(candidate.extent());
  return {axis, 0.5f * (candidate.min[axis] + candidate.max[axis])};
}

/// Partitions at `p`, recording the halves of the candidate box in the children.
NodeSplit split_at(std::span<PrimRef> refs, const NodeTask& task, const GlobalPlane& p) {
  NodeSplit split = partition(refs, task, p.axis, [plane = p.plane](float c) { return c < plane; });
  if (split.is_leaf) return split;
  split.left.candidate2.max[p.axis] = p.plane;
  split.right.candidate2.min[p.axis] = p.plane;
  return split;
}

/// The global heuristic (Wächter & Keller 2006, sec. 2.1): the plane halves the candidate box
/// on its longest axis. A plane that leaves a side empty is not emitted as a node: the
/// candidate box shrinks to the occupied half instead. Rather than partitioning once per
/// shrink, the centre bounds (gathered only when a first try fails) tell arithmetically how
/// far to shrink, so a node costs at most three passes over its refs and usually one.
NodeSplit split_global(std::span<PrimRef> refs, const NodeTask& task) {
  const GlobalPlane first = halve(task.candidate2);
  if (!(first.plane > task.candidate2.min[first.axis] &&
        first.plane < task.candidate2.max[first.axis]))
    return leaf();  // float precision exhausted
  if (NodeSplit split = split_at(refs, task, first); !split.is_leaf) return split;

  const BBox centers = center_bounds(refs, task);
  if (is_point(centers)) return leaf();  // coincident centres: no plane separates them
  NodeTask shrunk = task;
  BBox& candidate = shrunk.candidate2;
  // Each round halves one extent; float precision ends any sequence long before this.
  for (int round = 0; round < 1024; ++round) {
    const GlobalPlane p = halve(candidate);
    if (!(p.plane > candidate.min[p.axis] && p.plane < candidate.max[p.axis])) return leaf();
    if (centers.max[p.axis] < p.plane) {
      candidate.max[p.axis] = p.plane;
    } else if (centers.min[p.axis] >= p.plane) {
      candidate.min[p.axis] = p.plane;
    } else {
      return split_at(refs, shrunk, p);  // both sides hold a centre: cannot fail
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
  const BBox centers = center_bounds(refs, task);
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
  return partition(refs, task, axis, [&](float center2) {
    return std::min(bins - 1, std::uint32_t((center2 - lo) * scale)) < best_bin;
  });
}

}  // namespace

NodeTask root_task(std::span<const PrimRef> refs) {
  NodeTask task;
  task.end = static_cast<std::uint32_t>(refs.size());
  for (const PrimRef& r : refs) {
    task.candidate2.extend(r.lo * 2.0f).extend(r.hi * 2.0f);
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
