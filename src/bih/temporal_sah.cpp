#include "bihrt/bih/temporal_sah.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>

#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/ray.hpp"
#include "partition_build.hpp"
#include "sah_binning.hpp"
#include "sorted_build.hpp"

namespace bihrt {

namespace {

/// A node waiting to be built, with its region at each sample time.
struct TimedTask : NodeTask {
  std::array<BBox, kMaxTemporalSahSamples> regions;
};

struct TimedSplit {
  bool is_leaf = true;
  int axis = 0;
  float clip_left = 0.0f, clip_right = 0.0f;
  TimedTask left, right;
};

/// A clip plane at both ends of the interval.
struct EndPlanes {
  float first, second;
};

/// One side of a candidate split, accumulated bin by bin: its plane at both ends and its size.
struct Side {
  EndPlanes plane;
  std::uint32_t count = 0;
};

class TemporalSahSplitter {
 public:
  using Task = TimedTask;

  TemporalSahSplitter(std::span<const EndBoxes> end_boxes, const BihConfig& config)
      : end_boxes_(end_boxes), config_(config), samples_(config.temporal_sah_samples) {
    assert(samples_ >= 1 && samples_ <= kMaxTemporalSahSamples);
    for (std::uint32_t i = 0; i < samples_; ++i) times_[i] = temporal_sah_time(i, samples_);
  }

  TimedSplit operator()(std::span<PrimRef> refs, const TimedTask& task) const {
    if (task.size() <= config_.sah_max_leaf_size || task.depth >= config_.max_depth) return {};
    const BBox centers = detail::center_bounds(refs, task);
    Candidate best;
    for (int axis = 0; axis < 3; ++axis) {
      const detail::CentreBins bins = detail::centre_bins(centers, axis, config_);
      if (bins.count > 0) best = std::min(best, best_on_axis(refs, task, bins), by_cost);
    }
    if (best.bins.count == 0) return {};  // every centre coincides: no plane separates them
    float area = 0.0f;
    for (std::uint32_t i = 0; i < samples_; ++i) area += task.regions[i].half_area();
    if (detail::sah_keeps_leaf(best.cost, area, task, config_)) return {};
    return children(detail::partition_at_bin(refs, task, best.bins, best.first_right), task, best);
  }

 private:
  struct Candidate {
    float cost = kInfinity;
    detail::CentreBins bins;
    std::uint32_t first_right = 0;
    EndPlanes left{}, right{};  // the left side's upper plane, the right side's lower one
  };
  static bool by_cost(const Candidate& a, const Candidate& b) { return a.cost < b.cost; }

  struct Bin {
    EndPlanes max_hi{-kInfinity, -kInfinity}, min_lo{kInfinity, kInfinity};
    std::uint32_t count = 0;
  };

  // The blend of a plane to sample time i, as traversal blends it (without its outward pad).
  float plane_at(const EndPlanes& plane, std::uint32_t i) const {
    return lerp(plane.first, plane.second, times_[i]);
  }

  // The side's regions summed over the sample times, times its triangle count: a left side
  // keeps the part of each region below its plane, a right side the part above.
  float side_cost(const TimedTask& task, int axis, const Side& side, bool left) const {
    if (side.count == 0) return 0.0f;
    float area = 0.0f;
    for (std::uint32_t i = 0; i < samples_; ++i) {
      const float plane = plane_at(side.plane, i);
      area += left ? detail::clipped_area(task.regions[i], axis, -kInfinity, plane)
                   : detail::clipped_area(task.regions[i], axis, plane, kInfinity);
    }
    return area * float(side.count);
  }

  Candidate best_on_axis(std::span<const PrimRef> refs, const TimedTask& task,
                         const detail::CentreBins& bins) const {
    const int axis = bins.axis;
    std::array<Bin, detail::kMaxSahBins> bin;
    for (std::uint32_t i = task.begin; i < task.end; ++i) {
      Bin& b = bin[bins.bin(refs[i])];
      const EndBoxes& boxes = end_boxes_[refs[i].prim];
      b.max_hi.first = std::max(b.max_hi.first, boxes.first.max[axis]);
      b.max_hi.second = std::max(b.max_hi.second, boxes.second.max[axis]);
      b.min_lo.first = std::min(b.min_lo.first, boxes.first.min[axis]);
      b.min_lo.second = std::min(b.min_lo.second, boxes.second.min[axis]);
      ++b.count;
    }
    // Sweep from the right for every right side, then from the left.
    std::array<Side, detail::kMaxSahBins> right_of;
    Side right{{kInfinity, kInfinity}};
    for (std::uint32_t b = bins.count - 1; b > 0; --b) {
      right.plane.first = std::min(right.plane.first, bin[b].min_lo.first);
      right.plane.second = std::min(right.plane.second, bin[b].min_lo.second);
      right.count += bin[b].count;
      right_of[b] = right;
    }
    Candidate best;
    Side left{{-kInfinity, -kInfinity}};
    for (std::uint32_t b = 1; b < bins.count; ++b) {
      left.plane.first = std::max(left.plane.first, bin[b - 1].max_hi.first);
      left.plane.second = std::max(left.plane.second, bin[b - 1].max_hi.second);
      left.count += bin[b - 1].count;
      if (left.count == 0 || left.count == task.size()) continue;
      const float cost =
          side_cost(task, axis, left, true) + side_cost(task, axis, right_of[b], false);
      if (cost < best.cost) best = {cost, bins, b, left.plane, right_of[b].plane};
    }
    return best;
  }

  // The split's children, each region cut at its plane blended to each sample time.
  TimedSplit children(const NodeSplit& split, const TimedTask& task,
                      const Candidate& chosen) const {
    TimedSplit out{split.is_leaf, split.axis, split.clip_left, split.clip_right, {}, {}};
    static_cast<NodeTask&>(out.left) = split.left;
    static_cast<NodeTask&>(out.right) = split.right;
    for (std::uint32_t i = 0; i < samples_; ++i) {
      out.left.regions[i] = out.right.regions[i] = task.regions[i];
      float& left_max = out.left.regions[i].max[split.axis];
      float& right_min = out.right.regions[i].min[split.axis];
      left_max = std::min(left_max, plane_at(chosen.left, i));
      right_min = std::max(right_min, plane_at(chosen.right, i));
    }
    return out;
  }

  std::span<const EndBoxes> end_boxes_;
  const BihConfig& config_;
  std::uint32_t samples_;
  std::array<float, kMaxTemporalSahSamples> times_{};
};

}  // namespace

void make_end_boxes(std::span<const Face> faces, const VertexBounds& first,
                    const VertexBounds& second, std::vector<EndBoxes>& out) {
  out.resize(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      out[i] = {first.triangle_box(faces[i]), second.triangle_box(faces[i])};
  });
}

float temporal_sah_time(std::uint32_t i, std::uint32_t samples) {
  return samples == 1 ? 0.5f : float(i) / float(samples - 1);
}

void build_temporal_sah_bih(std::span<PrimRef> refs, std::span<const EndBoxes> end_boxes,
                            const BihConfig& config, BihTree& tree) {
  assert(refs.size() <= BihNode::kMaxIndex / 2);
  detail::start_tree(refs.size(), bounds_of(refs), config, tree);
  if (refs.empty()) return;
  // The keys are unused by the SAH, but every built tree's refs carry them.
  assign_keys(refs, GlobalGrid(tree.bounds));
  TimedTask root;
  static_cast<NodeTask&>(root) = root_task(refs, tree.bounds);
  // Traversal clips every ray to the root box first, whatever its time.
  root.regions.fill(tree.bounds);
  std::atomic<std::uint32_t> node_slots{1};
  tree.node_count = detail::PartitionBuild(refs, TemporalSahSplitter(end_boxes, config),
                                           config.parallel_threshold, tree, node_slots)
                        .build(0, root);
  tree.node_slots = node_slots.load();
}

}  // namespace bihrt
