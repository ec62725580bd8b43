// The three BIH strategies of the precomputed-BIH post's table, side by side:
//
// - EagerStrategy: blend the vertices to T and rebuild the whole BIH every frame.
// - LazyStrategy: blend and rebuild every frame, but build a node only when the first ray
//   reaches it (Wächter & Keller 2006, sec. 4).
// - PrecomputedStrategy: once, build one BIH per keyframe pair over the union of each
//   triangle's boxes in both keyframes; at a leaf, blend the triangle to the ray's local time
//   and intersect it. One tree serves every t in [0, 1] of its pair, so rays may carry their
//   own time (motion blur) at no extra cost. Optionally, splits chosen by the temporal SAH
//   (temporal_sah.hpp), and several trees per pair, each over a sub-interval of it
//   (sub_intervals.hpp).
//
// Empty-space cuts (empty_space_cuts.hpp): the precomputed trees get them once; eager's tree
// after a build when the frame before traced enough rays for them to pay; refit's at each build
// and again once its refits have loosened the tree; the lazy tree, node by node as it builds.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/empty_space_cuts.hpp"
#include "bihrt/bih/frame_build.hpp"
#include "bihrt/bih/keyframe_planes.hpp"
#include "bihrt/bih/lazy_bih.hpp"
#include "bihrt/bih/pair_tree_snapshot.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/bih/sub_intervals.hpp"
#include "bihrt/bih/tree_stats.hpp"
#include "bihrt/bih/triangle_leaf.hpp"
#include "bihrt/bih/vertex_bounds.hpp"
#include "bihrt/per_thread.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

class EagerStrategy : public Strategy {
 public:
  EagerStrategy(const Animation& animation, const BihConfig& config);

  std::string_view name() const override { return "eager"; }
  void prepare(float time) override;
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                            std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  void occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                           std::span<std::uint8_t> occluded) const override;
  TraversalCounts count_traversal(std::span<const Ray> rays) const override;
  FrameCounters frame_counters() const override;
  std::size_t memory_bytes() const override {
    return tree_.memory_bytes() + triangles_.size() * sizeof(TriangleVertices);
  }

  const BihTree& tree() const { return tree_; }
  /// Whether this frame's tree has empty-space cuts (EmptySpaceCutConfig::min_rays_per_triangle).
  bool cut_this_frame() const { return cut_this_frame_; }
  /// The rays the next frame is expected to trace, from a caller that knows them (auto, serving
  /// eager after idling): the cut rule goes by them when the last frame traced no batch here,
  /// rather than cutting for want of a figure.
  void expect_rays(std::size_t rays) { expected_rays_ = rays; }
  /// The frame's triangles in leaf-slot order, beside tree().prim_ids.
  std::span<const TriangleVertices> leaf_triangles() const { return triangles_; }

 protected:
  GatheredTriangles gathered_triangles() const { return {tree_.prim_ids, triangles_}; }
  void tally_batch(std::size_t rays) const { rays_since_prepare_.add(rays); }

  const Animation& animation_;
  BihConfig config_;
  BlendedFrame frame_;
  BihBuildScratch scratch_;
  BihTree tree_;
  std::vector<TriangleVertices> triangles_;  // the frame's triangles in leaf order
  EmptySpaceCutScratch cut_scratch_;
  bool cut_this_frame_ = false;
  // Rays traced in batches since the last prepare(): what decides whether cuts pay. Striped:
  // one counter that every thread's batches added to was a line the cores took from each other
  // on every batch, about 4% of the trace at 800x800 (tiles of 16x16 are 2,500 batches).
  mutable StripedTally rays_since_prepare_;
  std::size_t expected_rays_ = 0;  // expect_rays(), for the next prepare() only
};

/// Eager's tree, refitted to each new frame instead of rebuilt (refit_frame_bih()), and rebuilt
/// only once refitting has loosened it too far: when its surface area cost has grown past
/// kRebuildGrowth times the cost it had when built. Its empty-space cuts, refitted with it, are
/// chosen afresh only once the cost has grown past kRecutGrowth times the cost it had when they
/// were chosen. Same hits as eager; a frame costs a blend
/// and one pass over the nodes until the shape has moved far from the built one, but the
/// refitted tree traces slower than a new one, by more than its box areas suggest (the BIH's
/// clip planes overlap more as the triangles drift): refit pays where building dominates.
class RefitStrategy final : public EagerStrategy {
 public:
  /// Rebuild once the refitted tree's cost exceeds the freshly built tree's by this factor.
  /// Measured on the built-ins (bihrt bench --strategies refit, alternated): with leaves of up
  /// to 16 triangles (default_max_leaf_size()), 1.2 made the hand 5% faster at 200x200 than 1.1
  /// (1134, 1118, 1133 -> 1208, 1172, 1189 fps in three rounds with embree-refit beside it),
  /// level at 800x800 and on the others; 1.3 and 1.5 lost it again at both sizes (the hand at
  /// 800x800 143 -> 132), 1.05 lost 3% at 200x200 and 6% at 800x800. (With leaves of 4, 1.1 had
  /// beaten 1.25 by 4% and 7% on the hand, and 1.5 had let its tree loosen until it traced 1.7x
  /// slower than eager's.)
  static constexpr double kRebuildGrowth = 1.2;
  /// Choose the cuts afresh once the refitted tree's cost exceeds its cost at the last choice
  /// by this factor: about once between builds. Choosing them every frame doubled the prepare
  /// (`bih_build_bench --benchmark_filter=prepare/refit/`: Ben 3.7 against 1.7 ms, the
  /// hand 0.70 against 0.32) and made the frames 10% faster to trace on the hand, 0-6% on the
  /// others; never choosing them between builds traced the hand 5% slower than this.
  static constexpr double kRecutGrowth = 1.1;

  using EagerStrategy::EagerStrategy;

  std::string_view name() const override { return "refit"; }
  void prepare(float time) override;
  FrameCounters frame_counters() const override;

  /// Full builds so far, the first one included.
  std::size_t rebuilds() const { return rebuilds_; }
  /// Frames whose empty-space cuts were chosen afresh, the builds' included.
  std::size_t cut_choices() const { return cut_choices_; }
  std::size_t memory_bytes() const override {
    return EagerStrategy::memory_bytes() + refit_order_.memory_bytes();
  }

 private:
  void rebuild();

  double built_cost_ = 0.0;  // the tree's cost right after its last build
  double cut_cost_ = 0.0;    // the tree's cost when its cuts were last chosen
  std::size_t rebuilds_ = 0;
  std::size_t cut_choices_ = 0;
  bool rebuilt_this_frame_ = false;
  RefitOrder refit_order_;  // made again after each build and each choice of cuts
};

class LazyStrategy final : public Strategy {
 public:
  LazyStrategy(const Animation& animation, const BihConfig& config);

  std::string_view name() const override { return "lazy"; }
  void prepare(float time) override;
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                            std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  void occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                           std::span<std::uint8_t> occluded) const override;
  TraversalCounts count_traversal(std::span<const Ray> rays) const override;
  FrameCounters frame_counters() const override;
  std::size_t memory_bytes() const override;

  const LazyBih& tree() const { return tree_; }

 private:
  // The leaves' triangles, copied in leaf order as each leaf is built (LazyLeafFill).
  GatheredTriangles gathered_triangles() const { return {tree_.prim_ids(), triangles_}; }
  static void gather_leaf(void* self, std::span<const std::uint32_t> prim_ids, std::uint32_t first,
                          std::uint32_t count);

  const Animation& animation_;
  BihConfig config_;
  BlendedFrame frame_;
  std::vector<PrimRef> refs_;  // the frame's refs, which the lazy tree partitions as it goes
  std::vector<TriangleVertices> triangles_;  // in leaf-slot order, filled as leaves are built
  LazyBih tree_;
};

class PrecomputedStrategy final : public Strategy {
 public:
  /// Builds all K-1 keyframe-pair trees (the one-time cost reported by setup_ms()).
  PrecomputedStrategy(const Animation& animation, const BihConfig& config);

  std::string_view name() const override {
    return config_.heuristic == SplitHeuristic::kSah ? "precomputed-sah" : "precomputed";
  }
  /// Remembers which pair and local time rays without their own time use, and blends that
  /// pair's tree to the time (a PairTreeSnapshot) when the last frame traced enough rays to
  /// pay for it; otherwise O(1).
  void prepare(float time) override;
  bool traces_own_time() const override { return true; }
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                            std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  void occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                           std::span<std::uint8_t> occluded) const override;
  TraversalCounts count_traversal(std::span<const Ray> rays) const override;
  FrameCounters frame_counters() const override;
  double setup_ms() const override { return setup_ms_; }
  std::size_t memory_bytes() const override;

  /// The tree that serves rays at `at`: its pair's, or its sub-interval's (sub_intervals.hpp).
  const BihTree& tree_at(const KeyframeTime& at) const { return trees_[tree_time(at).tree]; }
  /// Whether this frame's rays at the prepared time trace the pair tree's snapshot.
  bool traces_snapshot() const { return snapshot_.holds(prepared_); }
  /// Hits per triangle of the pair tree (occlusion rays all count) that a frame's batches must
  /// find for the next frame to take a snapshot. Inside a frame a snapshot costs about 6 ns per
  /// triangle (the hand's 15,800 in 0.09 ms of the build column; `bih_build_bench
  /// --benchmark_filter=snapshot/` 0.053 ms) and saves 10-15 ns per hitting ray (`bihrt bench`'s
  /// trace and shade ms with and without: the hand at 800x800, 3.4 hits per triangle, 0.55 ms of
  /// its 5.1 ms trace; its secondary rays at 200x200, 1.3 per triangle, 0.29 ms): even near 0.4.
  /// Below it, the hand's primary rays at 200x200 (0.2) spent 0.085 ms to save 0.05; at 1 the
  /// fairy's secondary rays (1.4 per triangle of its moving part) come out level, and at 4, the
  /// figure before snapshots got cheaper, the hand at 800x800 and every 200x200 frame with
  /// ambient occlusion went without.
  static constexpr std::size_t kSnapshotHitsPerTriangle = 1;
  KeyframeTime locate(float time) const { return animation_.locate(time); }
  /// The tree of `at` as traversal sees it at that time: planes blended to it.
  BlendedPlaneNodes nodes_at(const KeyframeTime& at) const {
    const TreeTime tree = tree_time(at);
    return {trees_[tree.tree], second_planes_[tree.tree], tree.t};
  }
  /// The leaf triangles of the tree of `at`, blended between the pair's keyframes to at.t.
  BlendedTriangles triangles_at(const KeyframeTime& at) const;
  /// How many trees serve keyframe pair `pair`, each over an equal sub-interval of it.
  std::uint32_t sub_intervals(std::uint32_t pair) const { return sub_intervals_[pair]; }
  /// The box of all the trees of pair `pair`.
  BBox pair_bounds(std::uint32_t pair) const;

 private:
  struct BuildScratch;
  /// The trees of one pair, by sub-interval, with their planes at each one's second end.
  struct PairTrees {
    std::vector<BihTree> trees;
    std::vector<std::vector<SecondKeyframePlanes>> second_planes;
  };
  /// A tree and a time within its interval.
  struct TreeTime {
    std::uint32_t tree;
    float t;
  };
  TreeTime tree_time(const KeyframeTime& at) const {
    const SubIntervalTime within = locate_sub_interval(at.t, sub_intervals_[at.pair]);
    return {first_tree_[at.pair] + within.sub, within.t};
  }
  /// The trees of `pair` over `count` sub-intervals.
  PairTrees build_pair_trees(std::uint32_t pair, std::uint32_t count, BuildScratch& scratch) const;
  /// One tree over the interval from `first` to `second`, added to `out`.
  void build_tree(const VertexBounds& first, const VertexBounds& second, BuildScratch& scratch,
                  PairTrees& out) const;
  /// The trees that `--sub-intervals auto` chooses for `pair` (kMinSubIntervalGain).
  PairTrees choose_pair_trees(std::uint32_t pair, BuildScratch& scratch) const;
  KeyframeTime time_of(const Ray& ray) const {
    return ray.has_own_time() ? animation_.locate(ray.time) : prepared_;
  }
  /// Traces a batch run by run of one time, each through the snapshot where it holds that
  /// time, and counts the answers at the prepared time that did a hit's work (is_hit).
  template <class Answer, class TraceRun, class IsHit>
  void trace_batch(std::span<const Ray> rays, std::span<Answer> answers, TraceRun&& trace,
                   IsHit&& is_hit) const;
  /// Calls trace(first, count, at) for each run of consecutive rays that see the same pair and
  /// local time: a packet needs one tree and one blend of each triangle.
  template <class TraceRun>
  void for_each_time_run(std::span<const Ray> rays, TraceRun&& trace) const;

  const Animation& animation_;
  BihConfig config_;
  std::vector<BihTree> trees_;  // each pair's, by sub-interval, pair after pair
  std::vector<std::vector<SecondKeyframePlanes>> second_planes_;  // per tree, as its nodes
  std::vector<std::uint32_t> first_tree_;     // per pair: the index of its first tree
  std::vector<std::uint32_t> sub_intervals_;  // per pair: how many trees serve it
  KeyframeTime prepared_;
  double setup_ms_ = 0.0;
  PairTreeSnapshot snapshot_;
  // Hits at the prepared time found in batches since the last prepare(): what decides whether
  // a snapshot pays. Striped, as eager's ray count is.
  mutable StripedTally hits_at_prepared_time_;
};

/// The statistics of the tree a BIH strategy uses for global time T (after prepare(T)): the
/// frame's tree for eager, the fully expanded one for lazy (it expands the rest first), the
/// pair's tree for precomputed, or its sub-interval's, whose SAH cost is then given per ray
/// that hits the box of all the pair's trees, so that it compares with one tree's over the
/// pair. Nothing for strategies that are not BIHs.
std::optional<TreeStats> bih_tree_stats(const Strategy& strategy, float time);

}  // namespace bihrt
