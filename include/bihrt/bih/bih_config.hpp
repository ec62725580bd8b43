// BihConfig: the knobs of BIH construction, shared by the eager, lazy and precomputed builds.
#pragma once

#include <cstdint>

namespace bihrt {

/// The default leaf size of the global heuristic's trees on the ray kernels this machine runs
/// (simd/isa.hpp's active_isa()): 16 triangles where packets trace them (AVX2 and AVX-512), 4
/// on the scalar path. A packet tests a leaf's triangles one after another against all its
/// lanes, predictably, where every node step is two mispredictable branches; so larger leaves
/// and fewer nodes pay there, and building or refitting fewer nodes pays on every path. One
/// ray at a time, a triangle costs several node steps. `bihrt bench --strategies eager,lazy,refit
/// --leaf-size N`, two alternated runs on AVX-512: 16 against 4, eager at 200x200 1.09x-1.37x
/// (Ben), refit 1.05x-1.32x (Ben), lazy 1.02x-1.12x, at 800x800 0.99x-1.20x; 8, 12 and 24
/// measured between or level; on AVX2 (BIHRT_ISA=avx2) 16 beat 8 and 4 alike; on the scalar
/// path 16 was 12-15% slower than 4. Hits do not depend on it (any valid tree finds the same).
std::uint32_t default_max_leaf_size();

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

/// The least node that gets empty-space cuts in a tree of leaves of up to `max_leaf_size`
/// triangles, by the defaults' rule: the nodes that split get them, the leaves do not.
constexpr std::uint32_t cut_min_triangles_above_leaves(std::uint32_t max_leaf_size) {
  return max_leaf_size + 1;
}

/// Where the conversion step of empty_space_cuts.hpp puts empty-space cuts. The defaults were
/// measured on the built-ins (see empty_space_cuts.hpp).
struct EmptySpaceCutConfig {
  /// A node gets a cut on a side of its implied box that lies farther than this fraction of
  /// the box's extent on that axis from the node's triangles.
  float min_overhang = 0.3f;
  /// Most cuts above one node (the widest overhangs first); 0 turns cuts off.
  std::uint32_t max_cuts_per_node = 3;
  /// Only nodes with at least this many triangles get cuts: by default one more than the default
  /// leaf size, so that the nodes that split get them and the leaves do not (17 where packets
  /// trace, 5 on the scalar path, where the figure was chosen). A leaf's triangles cost a packet
  /// little, and cuts above the leaves of 5 to 16 made refit's prepare 10-15% dearer for
  /// nothing: `bihrt bench --scenes hand,ben --strategies refit,lazy --cut-min-size 5|17 --reps
  /// 5`, alternated twice, refit's prepare on Ben at 800x800 0.50, 0.52 -> 0.43, 0.45 ms and the
  /// hand's at 200x200 0.15, 0.13 -> 0.11, its trace and lazy's level.
  std::uint32_t min_triangles = cut_min_triangles_above_leaves(default_max_leaf_size());
  /// Eager cuts a frame's tree only when the frame before traced at least this many rays per
  /// triangle in batches, or none (no rays to go by: a first frame); 0: every frame. Ben at
  /// 200x200 traces half a ray per triangle, and its cuts cost 0.2 ms of prepare to save 0.1 of
  /// tracing; the hand there traces 2.5 and the doll 7, whose cuts cost 0.04 and 0.02 ms and
  /// save 0.13 and 0.11 (`bihrt bench --strategies eager --cut-min-rays 8|2`, alternated twice:
  /// the doll 1541, 1566 -> 1818, 1806 fps, the hand 1107 -> 1232; on the scalar path 432 ->
  /// 731 and 315 -> 497; the rest level). 8, the figure before, was measured with leaves of 4,
  /// whose trees have more nodes to cut. The lazy tree, which cuts as it builds, and refit's,
  /// which chooses its cuts about once between builds, always cut.
  std::uint32_t min_rays_per_triangle = 2;
};

/// Whether make_strategy() traces an animation's still triangles in a tree of their own, built
/// once (still_parts.hpp), and gives the strategy only the moving ones.
enum class StillParts : std::uint8_t {
  kAuto,      ///< apart when at least kMinStillFraction of the triangles are still
  kTogether,  ///< never: the strategy sees the whole mesh
  kApart,     ///< whenever some triangles are still and some move
};

/// BihConfig::sub_intervals: chosen per keyframe pair by what the trees cost
/// (kMinSubIntervalGain in sub_intervals.hpp).
inline constexpr std::uint32_t kAutoSubIntervals = 0;

struct BihConfig {
  /// A node with at most this many triangles becomes a leaf (trees by the global heuristic:
  /// the per-frame ones, and precomputed's); default_max_leaf_size() unless set.
  std::uint32_t max_leaf_size = default_max_leaf_size();
  /// The same for trees built by the SAH, once (precomputed-sah's, the still parts'): the SAH
  /// makes a leaf of at most this many only where no split pays, and there bigger leaves
  /// pay. Eight against four, in trace_bench (one thread, medians of 3 alternated runs): the
  /// fairy's primary and occlusion rays 3-4% faster (its still tree), precomputed-sah's primary
  /// rays 4-5% on the hand and Ben, within 3% either way on the rest. The per-frame trees were
  /// slower with eight.
  std::uint32_t sah_max_leaf_size = 8;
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
  /// Empty-space cuts added to the built trees of eager, refit and precomputed, and made by the
  /// lazy tree with each node it builds.
  EmptySpaceCutConfig cuts;
  /// Precomputed trees only: store each clip plane at both keyframes of the pair and blend the
  /// two to the ray's time (keyframe_planes.hpp); off, the planes bound the union of both.
  bool keyframe_planes = true;
  /// Precomputed SAH trees with keyframe planes only: score each split by its cost summed over
  /// this many times of the pair, the planes blended to each (the temporal SAH,
  /// temporal_sah.hpp; at most kMaxTemporalSahSamples); 0 scores the union boxes' planes.
  std::uint32_t temporal_sah_samples = 0;
  /// Precomputed trees only: trees per keyframe pair, each over an equal sub-interval of it
  /// (sub_intervals.hpp): 1, 2, 4 or 8, or kAutoSubIntervals to choose per pair.
  std::uint32_t sub_intervals = 1;
  StillParts still_parts = StillParts::kAuto;
};

/// The leaf size limit of the trees `config` builds: max_leaf_size, or sah_max_leaf_size.
inline std::uint32_t leaf_size_limit(const BihConfig& config) {
  return config.heuristic == SplitHeuristic::kSah ? config.sah_max_leaf_size : config.max_leaf_size;
}

}  // namespace bihrt
