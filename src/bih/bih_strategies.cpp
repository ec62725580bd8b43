#include "bihrt/bih/bih_strategies.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <chrono>
#include <iterator>
#include <utility>

#include "bihrt/bih/batch_trace.hpp"
#include "bihrt/bih/sub_intervals.hpp"
#include "bihrt/bih/temporal_sah.hpp"
#include "bihrt/bih/traversal_counts.hpp"
#include "bihrt/bih/triangle_leaf.hpp"

namespace bihrt {

// ---- eager -------------------------------------------------------------------------------

EagerStrategy::EagerStrategy(const Animation& animation, const BihConfig& config)
    : animation_(animation), config_(config) {
  assert(config.max_depth <= kMaxTraversalDepth && "make_strategy() refuses deeper trees");
}

void EagerStrategy::prepare(float time) {
  // A frame after one without batches (the first, one after idling under auto, or a caller
  // tracing single rays) goes by the rays a caller expects, or, with none, is cut.
  std::size_t rays = rays_since_prepare_.take();
  if (rays == 0) rays = expected_rays_;
  expected_rays_ = 0;
  cut_this_frame_ =
      rays == 0 || rays >= config_.cuts.min_rays_per_triangle * animation_.triangle_count();
  frame_.blend(animation_, time);
  build_frame_bih(animation_.faces(), frame_, config_, tree_, scratch_, triangles_);
  if (cut_this_frame_)
    add_empty_space_cuts(tree_, triangles_, scratch_, config_.cuts, cut_scratch_);
}

Hit EagerStrategy::intersect(const Ray& ray) const {
  return intersect_triangles(tree_, tree_.bounds, gathered_triangles(), ray);
}

bool EagerStrategy::occluded(const Ray& ray) const {
  return occluded_triangles(tree_, tree_.bounds, gathered_triangles(), ray);
}

void EagerStrategy::intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const {
  tally_batch(rays.size());
  intersect_triangles_batch(tree_, tree_.bounds, gathered_triangles(), rays, hits);
}

void EagerStrategy::intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                                         std::span<Hit> hits) const {
  tally_batch(rays.size());
  intersect_triangles_batch(still, tree_, tree_.bounds, gathered_triangles(), rays, hits);
}

void EagerStrategy::occluded_batch(std::span<const Ray> rays,
                                   std::span<std::uint8_t> occluded) const {
  tally_batch(rays.size());
  occluded_triangles_batch(tree_, tree_.bounds, gathered_triangles(), rays, occluded);
}

void EagerStrategy::occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                                        std::span<std::uint8_t> occluded) const {
  tally_batch(rays.size());
  occluded_triangles_batch(still, tree_, tree_.bounds, gathered_triangles(), rays, occluded);
}

TraversalCounts EagerStrategy::count_traversal(std::span<const Ray> rays) const {
  return count_rays(tree_, tree_.bounds, gathered_triangles(), rays);
}

FrameCounters EagerStrategy::frame_counters() const {
  return {tree_.node_count, tree_.node_count, animation_.triangle_count(),
          animation_.triangle_count()};
}

// ---- refit -------------------------------------------------------------------------------

void RefitStrategy::prepare(float time) {
  frame_.blend(animation_, time);
  // Only a refit tells how loose the tree has become, so a frame that rebuilds pays for one
  // refit as well.
  const double cost = rebuilds_ == 0 ? 0.0
                                     : refit_frame_bih(animation_.faces(), frame_, tree_,
                                                       triangles_, scratch_, true, &refit_order_);
  rebuilt_this_frame_ = rebuilds_ == 0 || cost > kRebuildGrowth * built_cost_;
  if (rebuilt_this_frame_) return rebuild();
  // The refit moved the cuts' planes with their triangles, so they stay valid, if no longer
  // where the rule would put them.
  if (cost > kRecutGrowth * cut_cost_) {
    add_empty_space_cuts(tree_, triangles_, scratch_, config_.cuts, cut_scratch_);
    refit_order_.clear();
    cut_cost_ = cost;
    ++cut_choices_;
  }
}

void RefitStrategy::rebuild() {
  build_frame_bih(animation_.faces(), frame_, config_, tree_, scratch_, triangles_);
  // Cut as eager cuts a new tree, from the facts the build left, before the order is made.
  add_empty_space_cuts(tree_, triangles_, scratch_, config_.cuts, cut_scratch_);
  ++cut_choices_;
  refit_order_.clear();
  // The same measure as a refit's, so that the two compare (cuts count for nothing in it);
  // the planes come out unchanged.
  built_cost_ = refit_frame_bih(animation_.faces(), frame_, tree_, triangles_, scratch_, false,
                                &refit_order_);
  cut_cost_ = built_cost_;
  ++rebuilds_;
}

FrameCounters RefitStrategy::frame_counters() const {
  FrameCounters counters = EagerStrategy::frame_counters();
  if (!rebuilt_this_frame_) counters.nodes_built = counters.prims_in_leaves = 0;
  return counters;
}

// ---- lazy --------------------------------------------------------------------------------

LazyStrategy::LazyStrategy(const Animation& animation, const BihConfig& config)
    : animation_(animation), config_(config) {
  assert(config.max_depth <= kMaxTraversalDepth && "make_strategy() refuses deeper trees");
}

void LazyStrategy::prepare(float time) {
  frame_.blend(animation_, time);
  const RefsSummary summary = make_keyed_prim_refs(animation_.faces(), frame_, refs_);
  triangles_.resize(refs_.size());
  tree_.reset(refs_, summary, frame_.bounds, frame_.grid, config_,
              {&LazyStrategy::gather_leaf, this});
}

void LazyStrategy::gather_leaf(void* self, std::span<const std::uint32_t> prim_ids,
                               std::uint32_t first, std::uint32_t count) {
  auto& lazy = *static_cast<LazyStrategy*>(self);
  const std::span<const Face> faces = lazy.animation_.faces();
  const std::span<const Vec3> positions = lazy.frame_.positions;
  for (std::uint32_t slot = first; slot < first + count; ++slot) {
    const Face& f = faces[prim_ids[slot]];
    lazy.triangles_[slot] = {positions[f[0]], positions[f[1]], positions[f[2]]};
  }
}

Hit LazyStrategy::intersect(const Ray& ray) const {
  return intersect_triangles(tree_, tree_.bounds(), gathered_triangles(), ray);
}

bool LazyStrategy::occluded(const Ray& ray) const {
  return occluded_triangles(tree_, tree_.bounds(), gathered_triangles(), ray);
}

void LazyStrategy::intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const {
  intersect_triangles_batch(tree_, tree_.bounds(), gathered_triangles(), rays, hits);
}

void LazyStrategy::intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                                        std::span<Hit> hits) const {
  intersect_triangles_batch(still, tree_, tree_.bounds(), gathered_triangles(), rays, hits);
}

void LazyStrategy::occluded_batch(std::span<const Ray> rays,
                                  std::span<std::uint8_t> occluded) const {
  occluded_triangles_batch(tree_, tree_.bounds(), gathered_triangles(), rays, occluded);
}

void LazyStrategy::occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                                       std::span<std::uint8_t> occluded) const {
  occluded_triangles_batch(still, tree_, tree_.bounds(), gathered_triangles(), rays, occluded);
}

TraversalCounts LazyStrategy::count_traversal(std::span<const Ray> rays) const {
  return count_rays(tree_, tree_.bounds(), gathered_triangles(), rays);
}

FrameCounters LazyStrategy::frame_counters() const {
  return {tree_.nodes_built(), 0, tree_.prims_in_leaves(), animation_.triangle_count()};
}

std::size_t LazyStrategy::memory_bytes() const {
  return tree_.memory_bytes() + refs_.size() * sizeof(PrimRef) +
         triangles_.size() * sizeof(TriangleVertices);
}

// ---- precomputed -------------------------------------------------------------------------

namespace {

// The temporal SAH scores the planes that traversal blends; with union planes the union SAH
// scores what rays see.
bool uses_temporal_sah(const BihConfig& config) {
  return config.heuristic == SplitHeuristic::kSah && config.keyframe_planes &&
         config.temporal_sah_samples > 0;
}

}  // namespace

/// What building one pair tree after another reuses.
struct PrecomputedStrategy::BuildScratch {
  std::vector<PrimRef> refs;
  std::vector<EndBoxes> end_boxes;
  BihBuildScratch build;
  EmptySpaceCutScratch cuts;
};

namespace {

/// The SAH cost of a pair's trees averaged over the middles of the eighths of the pair (each
/// sub-interval's middle, up to 8), per ray that hits `reference`.
double time_averaged_cost(std::span<const BihTree> trees,
                          std::span<const std::vector<SecondKeyframePlanes>> second_planes,
                          const BBox& reference) {
  const auto count = static_cast<std::uint32_t>(trees.size());
  double sum = 0.0;
  for (int eighth = 0; eighth < 8; ++eighth) {
    const SubIntervalTime at = locate_sub_interval((float(eighth) + 0.5f) / 8.0f, count);
    const BihTree& tree = trees[at.sub];
    const double cost =
        compute_tree_stats(BlendedPlaneNodes{tree, second_planes[at.sub], at.t}, tree.bounds)
            .sah_cost;
    sum += cost * double(tree.bounds.half_area()) / std::max(double(reference.half_area()), 1e-30);
  }
  return sum / 8.0;
}

}  // namespace

PrecomputedStrategy::PrecomputedStrategy(const Animation& animation, const BihConfig& config)
    : animation_(animation), config_(config) {
  assert(config.max_depth <= kMaxTraversalDepth && "make_strategy() refuses deeper trees");
  assert((config.sub_intervals == kAutoSubIntervals ||
          valid_sub_interval_count(config.sub_intervals)) &&
         "make_strategy() refuses other counts");
  const auto start = std::chrono::steady_clock::now();
  BuildScratch scratch;
  for (std::uint32_t pair = 0; pair < animation.pair_count(); ++pair) {
    PairTrees built = config.sub_intervals == kAutoSubIntervals
                          ? choose_pair_trees(pair, scratch)
                          : build_pair_trees(pair, config.sub_intervals, scratch);
    first_tree_.push_back(static_cast<std::uint32_t>(trees_.size()));
    sub_intervals_.push_back(static_cast<std::uint32_t>(built.trees.size()));
    std::move(built.trees.begin(), built.trees.end(), std::back_inserter(trees_));
    std::move(built.second_planes.begin(), built.second_planes.end(),
              std::back_inserter(second_planes_));
  }
  setup_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void PrecomputedStrategy::prepare(float time) {
  prepared_ = animation_.locate(time);
  // A playback's frames hit the mesh about as often as the last one did: take its hits as this
  // frame's. Hits rather than rays, since a ray that misses the mesh (or, with the still parts
  // apart, stops at a still triangle first) visits few of the tree's nodes; occlusion rays all
  // count, since they start on the surface.
  const std::size_t hits = hits_at_prepared_time_.take();
  const BihTree& tree = tree_at(prepared_);
  if (hits < kSnapshotHitsPerTriangle * tree.prim_ids.size()) return snapshot_.clear();
  if (snapshot_.holds(prepared_)) return;
  snapshot_.take(nodes_at(prepared_), triangles_at(prepared_), prepared_);
}

PrecomputedStrategy::PairTrees PrecomputedStrategy::choose_pair_trees(std::uint32_t pair,
                                                                      BuildScratch& scratch) const {
  PairTrees best = build_pair_trees(pair, 1, scratch);
  // Costs per ray hitting the one tree's box, which holds the others' up to their padding.
  const BBox reference = best.trees.front().bounds;
  double cost = time_averaged_cost(best.trees, best.second_planes, reference);
  for (auto count = std::uint32_t(2); count <= kMaxSubIntervals; count *= 2) {
    PairTrees doubled = build_pair_trees(pair, count, scratch);
    const double doubled_cost = time_averaged_cost(doubled.trees, doubled.second_planes, reference);
    if (!doubling_sub_intervals_pays(cost, doubled_cost)) break;
    best = std::move(doubled);
    cost = doubled_cost;
  }
  return best;
}

PrecomputedStrategy::PairTrees PrecomputedStrategy::build_pair_trees(std::uint32_t pair,
                                                                     std::uint32_t count,
                                                                     BuildScratch& scratch) const {
  const std::span<const Vec3> start = animation_.pair_start(pair), end = animation_.pair_end(pair);
  PairTrees out;
  if (count == 1) {
    build_tree(VertexBounds::exact(start), VertexBounds::exact(end), scratch, out);
    return out;
  }
  SubIntervalEnd first, second;
  sub_interval_end(start, end, 0.0f, first);
  for (std::uint32_t sub = 0; sub < count; ++sub) {
    sub_interval_end(start, end, float(sub + 1) / float(count), second);
    build_tree(first.bounds(), second.bounds(), scratch, out);
    std::swap(first, second);
  }
  return out;
}

void PrecomputedStrategy::build_tree(const VertexBounds& first, const VertexBounds& second,
                                     BuildScratch& scratch, PairTrees& out) const {
  const std::span<const Face> faces = animation_.faces();
  BihTree& tree = out.trees.emplace_back();
  std::vector<SecondKeyframePlanes>& second_planes = out.second_planes.emplace_back();
  make_union_prim_refs(faces, first, second, scratch.refs);
  if (uses_temporal_sah(config_)) {
    make_end_boxes(faces, first, second, scratch.end_boxes);
    build_temporal_sah_bih(scratch.refs, scratch.end_boxes, config_, tree);
  } else {
    build_bih(scratch.refs, config_, tree, scratch.build);
  }
  add_empty_space_cuts(tree, scratch.refs, config_.cuts, scratch.cuts);
  // The tree keeps only nodes and ids; shed the worst-case reserve of the node array.
  tree.nodes.resize(tree.node_slots);
  tree.nodes.shrink_to_fit();
  if (config_.keyframe_planes) {
    fit_keyframe_planes(tree, faces, first, second, second_planes);
  } else {
    second_planes.resize(tree.node_slots);
    for (std::uint32_t i = 0; i < tree.node_slots; ++i)
      second_planes[i] = {tree.nodes[i].clip_left(), tree.nodes[i].clip_right()};
  }
}

BBox PrecomputedStrategy::pair_bounds(std::uint32_t pair) const {
  BBox box;
  for (std::uint32_t sub = 0; sub < sub_intervals_[pair]; ++sub)
    box.extend(trees_[first_tree_[pair] + sub].bounds);
  return box;
}

BlendedTriangles PrecomputedStrategy::triangles_at(const KeyframeTime& at) const {
  // Blended between the pair's keyframes at the ray's own time, whichever tree serves it.
  return {tree_at(at).prim_ids, animation_.faces(), animation_.pair_start(at.pair),
          animation_.pair_end(at.pair), at.t};
}

Hit PrecomputedStrategy::intersect(const Ray& ray) const {
  const KeyframeTime at = time_of(ray);
  return intersect_triangles(nodes_at(at), tree_at(at).bounds, triangles_at(at), ray);
}

bool PrecomputedStrategy::occluded(const Ray& ray) const {
  const KeyframeTime at = time_of(ray);
  return occluded_triangles(nodes_at(at), tree_at(at).bounds, triangles_at(at), ray);
}

template <class TraceRun>
void PrecomputedStrategy::for_each_time_run(std::span<const Ray> rays, TraceRun&& trace) const {
  std::size_t first = 0;
  while (first < rays.size()) {
    const KeyframeTime at = time_of(rays[first]);
    std::size_t end = first + 1;
    while (end < rays.size()) {
      // Rays of one batch mostly share their time to the bit: locate only where it changes.
      if (std::bit_cast<std::uint32_t>(rays[end].time) !=
          std::bit_cast<std::uint32_t>(rays[end - 1].time)) {
        const KeyframeTime next = time_of(rays[end]);
        if (next.pair != at.pair || next.t != at.t) break;
      }
      ++end;
    }
    trace(first, end - first, at);
    first = end;
  }
}

template <class Answer, class TraceRun, class IsHit>
void PrecomputedStrategy::trace_batch(std::span<const Ray> rays, std::span<Answer> answers,
                                      TraceRun&& trace, IsHit&& is_hit) const {
  for_each_time_run(rays, [&](std::size_t first, std::size_t count, const KeyframeTime& at) {
    const BihTree& tree = tree_at(at);
    const auto run = rays.subspan(first, count);
    const auto out = answers.subspan(first, count);
    if (snapshot_.holds(at))
      trace(snapshot_.nodes(), tree.bounds, snapshot_.triangles(tree.prim_ids), run, out);
    else
      trace(nodes_at(at), tree.bounds, triangles_at(at), run, out);
    // Only rays at the prepared time could use a snapshot (not those of an open shutter).
    if (!identical(at, prepared_)) return;
    const auto hits = static_cast<std::size_t>(std::count_if(out.begin(), out.end(), is_hit));
    hits_at_prepared_time_.add(hits);
  });
}

void PrecomputedStrategy::intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const {
  trace_batch(
      rays, hits,
      [](const auto& nodes, const BBox& bounds, const auto& triangles, auto run, auto out) {
        intersect_triangles_batch(nodes, bounds, triangles, run, out);
      },
      [](const Hit& hit) { return hit.found(); });
}

void PrecomputedStrategy::intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                                               std::span<Hit> hits) const {
  trace_batch(
      rays, hits,
      [&](const auto& nodes, const BBox& bounds, const auto& triangles, auto run, auto out) {
        intersect_triangles_batch(still, nodes, bounds, triangles, run, out);
      },
      // Only hits in the pair tree say what its snapshot would save.
      [&](const Hit& hit) { return hit.found() && !still.is_still[hit.prim]; });
}

void PrecomputedStrategy::occluded_batch(std::span<const Ray> rays,
                                         std::span<std::uint8_t> occluded) const {
  trace_batch(
      rays, occluded,
      [](const auto& nodes, const BBox& bounds, const auto& triangles, auto run, auto out) {
        occluded_triangles_batch(nodes, bounds, triangles, run, out);
      },
      // Occlusion rays start on the surface (shadows, ambient occlusion): each does a hit's
      // work in the tree whether it is blocked or not.
      [](std::uint8_t) { return true; });
}

void PrecomputedStrategy::occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                                              std::span<std::uint8_t> occluded) const {
  trace_batch(
      rays, occluded,
      [&](const auto& nodes, const BBox& bounds, const auto& triangles, auto run, auto out) {
        occluded_triangles_batch(still, nodes, bounds, triangles, run, out);
      },
      // Whether the still tree or the pair tree blocked a ray is not told; a ray left open went
      // all the way through the pair tree.
      [](std::uint8_t blocked) { return blocked == 0; });
}

TraversalCounts PrecomputedStrategy::count_traversal(std::span<const Ray> rays) const {
  TraversalCounts counts;
  for (const Ray& ray : rays) {
    const KeyframeTime at = time_of(ray);
    count_ray(nodes_at(at), tree_at(at).bounds, triangles_at(at), ray, counts);
  }
  return counts;
}

FrameCounters PrecomputedStrategy::frame_counters() const {
  return {0, tree_at(prepared_).node_count, 0, animation_.triangle_count()};
}

std::size_t PrecomputedStrategy::memory_bytes() const {
  std::size_t bytes = 0;
  for (const BihTree& tree : trees_) bytes += tree.memory_bytes();
  for (const auto& planes : second_planes_) bytes += planes.size() * sizeof(SecondKeyframePlanes);
  return bytes + snapshot_.memory_bytes();
}

// ---- statistics --------------------------------------------------------------------------

std::optional<TreeStats> bih_tree_stats(const Strategy& strategy, float time) {
  if (const auto* eager = dynamic_cast<const EagerStrategy*>(&strategy))
    return compute_tree_stats(eager->tree(), eager->tree().bounds);
  if (const auto* lazy = dynamic_cast<const LazyStrategy*>(&strategy)) {
    lazy->tree().build_all();
    return compute_tree_stats(lazy->tree(), lazy->tree().bounds());
  }
  if (const auto* precomputed = dynamic_cast<const PrecomputedStrategy*>(&strategy)) {
    const KeyframeTime at = precomputed->locate(time);
    const BBox& bounds = precomputed->tree_at(at).bounds;
    TreeStats stats = compute_tree_stats(precomputed->nodes_at(at), bounds);
    // Of the rays that hit the pair's box, those that hit the sub-interval's.
    if (precomputed->sub_intervals(at.pair) > 1)
      stats.sah_cost *= double(bounds.half_area()) /
                        std::max(double(precomputed->pair_bounds(at.pair).half_area()), 1e-30);
    return stats;
  }
  return std::nullopt;
}

}  // namespace bihrt
