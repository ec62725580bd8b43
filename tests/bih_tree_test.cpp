// The trees themselves, compared across constructions that share no code path: the eager
// frame build (keys, one radix sort, a walk that fills the leaves), the general build over
// PrimRefs, and the lazy tree (in-place partitions by key bit, never sorting). The global
// heuristic defines one tree per frame, so all three must agree node for node: same split
// axes and clip planes, same triangles in every leaf. A wrong sort, split search or clip plane
// in any one of them shows up here as a structural difference, before any ray is traced.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <vector>

#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/bih/empty_space_cuts.hpp"
#include "bihrt/bih/frame_build.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/strategies.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

/// Appends a description of the subtree at `index` that does not depend on where its nodes
/// sit in memory or in which order a leaf lists its triangles.
template <class Tree>
void describe(const Tree& tree, std::span<const std::uint32_t> prim_ids, std::uint32_t index,
              std::string& out) {
  const BihNode& node = tree.node(index);
  if (node.is_leaf()) {
    std::vector<std::uint32_t> prims(prim_ids.begin() + node.first_prim(),
                                     prim_ids.begin() + node.first_prim() + node.prim_count());
    std::sort(prims.begin(), prims.end());
    out += "[";
    for (std::uint32_t p : prims) out.append(std::to_string(p)).append(" ");
    out += "]";
    return;
  }
  // Appended piece by piece: GCC 12 warns (-Wrestrict, wrongly) on chains of string +.
  for (const std::string& part : {std::string("("), std::to_string(node.axis()),
                                  std::to_string(std::bit_cast<std::uint32_t>(node.clip_left())),
                                  std::to_string(std::bit_cast<std::uint32_t>(node.clip_right()))})
    out.append(part).append(" ");
  describe(tree, prim_ids, node.left_child(), out);
  describe(tree, prim_ids, node.right_child(), out);
  out += ")";
}

std::string describe(const BihTree& tree) {
  std::string out;
  describe(tree, tree.prim_ids, 0, out);
  return out;
}

std::string describe(const LazyBih& tree) {
  tree.build_all();
  std::string out;
  describe(tree, tree.prim_ids(), 0, out);
  return out;
}

/// Builds the frame at `time` in all three ways and expects one tree; also checks that the
/// eager leaves hold the vertices of the triangles they name. The builds are compared before
/// the empty-space cuts (the general build has none), then eager's tree and lazy's with their
/// cuts, cut for cut (empty_space_cuts_test.cpp checks the cuts against their rule).
void expect_one_tree(const Animation& animation, float time, BihConfig config = {}) {
  SCOPED_TRACE("time " + std::to_string(time));
  {
    EagerStrategy eager(animation, config);
    eager.prepare(time);
    LazyStrategy lazy(animation, config);
    lazy.prepare(time);
    EXPECT_EQ(describe(eager.tree()), describe(lazy.tree()));
  }
  config.cuts.max_cuts_per_node = 0;
  EagerStrategy eager(animation, config);
  eager.prepare(time);
  LazyStrategy lazy(animation, config);
  lazy.prepare(time);

  std::vector<Vec3> positions(animation.vertex_count());
  animation.blend_positions(time, positions);
  std::vector<PrimRef> refs;
  make_prim_refs(animation.faces(), positions, refs);
  BihTree general;
  build_bih(refs, config, general);

  const std::string eager_tree = describe(eager.tree());
  EXPECT_EQ(eager_tree, describe(general));
  EXPECT_EQ(eager_tree, describe(lazy.tree()));
  EXPECT_EQ(eager.tree().bounds, general.bounds);
  EXPECT_EQ(eager.tree().node_count, general.node_count);

  // Every triangle sits in exactly one leaf slot, with its own vertices beside it.
  const BihTree& tree = eager.tree();
  std::vector<int> seen(animation.triangle_count(), 0);
  for (std::uint32_t slot = 0; slot < tree.prim_ids.size(); ++slot) {
    const std::uint32_t prim = tree.prim_ids[slot];
    ASSERT_LT(prim, animation.triangle_count());
    ++seen[prim];
    const Face& f = animation.faces()[prim];
    const LeafTriangle leaf = GatheredTriangles{tree.prim_ids, eager.leaf_triangles()}(slot);
    EXPECT_EQ(leaf.a, positions[f[0]]);
    EXPECT_EQ(leaf.b, positions[f[1]]);
    EXPECT_EQ(leaf.c, positions[f[2]]);
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), std::ptrdiff_t(seen.size()));
}

TEST(BihTree, EagerGeneralAndLazyBuildsMakeOneTreeOnASoup) {
  const Animation soup = test::make_triangle_soup(5000, 3, 0.3f, 21);
  for (float time : {0.0f, 0.6f, 2.0f}) expect_one_tree(soup, time);
}

TEST(BihTree, EagerGeneralAndLazyBuildsMakeOneTreeWithDuplicates) {
  // Many triangles in one finest grid cell: the builds leave the sorted keys and partition.
  const Animation sphere = test::make_sphere(30, 40);
  std::vector<Face> faces(sphere.faces().begin(), sphere.faces().end());
  for (int copy = 0; copy < 12; ++copy) faces.push_back(sphere.faces()[7]);
  const auto animation = Animation::create(
      faces, {std::vector<Vec3>(sphere.keyframe(0).begin(), sphere.keyframe(0).end())});
  ASSERT_TRUE(animation);
  expect_one_tree(*animation, 0.0f);
  BihConfig one_per_leaf;
  one_per_leaf.max_leaf_size = 1;
  expect_one_tree(*animation, 0.0f, one_per_leaf);
}

TEST(BihTree, EagerGeneralAndLazyBuildsMakeOneTreeOnTheDoll) {
  const auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  for (float time : {0.0f, 7.25f, 28.0f}) expect_one_tree(*doll, time);
  BihConfig small_leaves;  // deeper trees than the packet paths' default leaves make
  small_leaves.max_leaf_size = 2;
  expect_one_tree(*doll, 7.25f, small_leaves);
  BihConfig small_parallel_tasks;  // many parallel tasks, each claiming its own node blocks
  small_parallel_tasks.parallel_threshold = 64;
  expect_one_tree(*doll, 13.5f, small_parallel_tasks);
}

TEST(BihTree, VerticesOutsideEveryTriangleDoNotWidenTheTree) {
  // A vertex no triangle uses, far away: the tree's box must still be the triangles' box.
  const Animation soup = test::make_triangle_soup(800, 2, 0.1f, 4);
  std::vector<std::vector<Vec3>> keyframes;
  for (std::size_t k = 0; k < soup.keyframe_count(); ++k) {
    keyframes.emplace_back(soup.keyframe(k).begin(), soup.keyframe(k).end());
    keyframes.back().push_back({1000.0f, -500.0f, 42.0f});
  }
  const auto stray = Animation::create(std::vector<Face>(soup.faces().begin(), soup.faces().end()),
                                       std::move(keyframes));
  ASSERT_TRUE(stray);
  EXPECT_TRUE(soup.uses_every_vertex());
  EXPECT_FALSE(stray->uses_every_vertex());

  EagerStrategy eager(*stray, {});
  eager.prepare(0.5f);
  std::vector<Vec3> positions(stray->vertex_count());
  stray->blend_positions(0.5f, positions);
  BBox triangles;
  for (const Face& f : stray->faces())
    for (std::uint32_t v : f) triangles.extend(positions[v]);
  EXPECT_EQ(eager.tree().bounds, triangles);
  expect_one_tree(*stray, 0.5f);
}

/// Builds the SAH tree, leaves of one triangle, over three triangles: two whose doubled centres
/// differ only on x, in a way that bins over x cannot take, and a third far up y. The x axis
/// must be passed over: the root splits on y, and the first two share a leaf.
void expect_sah_passes_over_x(const std::vector<Vec3>& vertices) {
  const std::vector<Face> faces = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
  std::vector<PrimRef> refs;
  make_prim_refs(faces, vertices, refs);
  BihConfig sah;
  sah.heuristic = SplitHeuristic::kSah;
  sah.sah_max_leaf_size = 1;
  BihTree tree;
  build_bih(refs, sah, tree);
  const BihNode& root = tree.node(0);
  ASSERT_FALSE(root.is_leaf());
  EXPECT_EQ(root.axis(), 1);
  std::vector<std::uint32_t> leaf_sizes;
  for (const std::uint32_t child : {root.left_child(), root.right_child()}) {
    ASSERT_TRUE(tree.node(child).is_leaf());
    leaf_sizes.push_back(tree.node(child).prim_count());
  }
  std::sort(leaf_sizes.begin(), leaf_sizes.end());
  EXPECT_EQ(leaf_sizes, (std::vector<std::uint32_t>{1, 2}));
}

TEST(BihTree, SahPassesOverAnAxisItsCentresSpreadOnlySubnormallyAlong) {
  // In the planes x = 0 and x = 1e-45, the doubled centres a few subnormals apart on x: bins
  // over x would scale by 16 / 3e-45, which overflows, and bin the centre at the low end at
  // 0 * infinity: NaN, converted to a bin index (undefined behaviour, which the sanitized run
  // stops at).
  const std::vector<Vec3> vertices = {{0, 0, 0},      {0, 1, 0},      {0, 0, 1},
                                      {1e-45f, 0, 0}, {1e-45f, 1, 0}, {1e-45f, 0, 1},
                                      {0, 5, 0},      {0, 6, 0},      {0, 5, 1}};
  ASSERT_GT(vertices[3].x, 0.0f) << "the subnormal must survive as a subnormal";
  expect_sah_passes_over_x(vertices);
}

TEST(BihTree, SahPassesOverAnAxisItsCentresSpreadToInfinityAlong) {
  // The second triangle spans x = 2e38 to 3e38, so its doubled centre on x overflows to
  // infinity: the centres' extent is infinite, the bins' scale 0, and that centre would bin at
  // infinity * 0, NaN, converted to a bin index (the obj fuzzer found it in CI's 60 s run; the
  // sanitized run of this test stopped there). The areas overflow too, so the SAH may keep
  // all three in one leaf; whatever it makes must hold each triangle once.
  const std::vector<Vec3> vertices = {{0, 0, 0},     {0, 1, 0},     {0, 0, 1},
                                      {2e38f, 0, 0}, {3e38f, 1, 0}, {2e38f, 0, 1},
                                      {0, 5, 0},     {0, 6, 0},     {0, 5, 1}};
  const std::vector<Face> faces = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
  std::vector<PrimRef> refs;
  make_prim_refs(faces, vertices, refs);
  ASSERT_FALSE(std::isfinite(refs[1].center2(0)));
  BihConfig sah;
  sah.heuristic = SplitHeuristic::kSah;
  sah.sah_max_leaf_size = 1;
  BihTree tree;
  build_bih(refs, sah, tree);
  std::vector<std::uint32_t> ids(tree.prim_ids.begin(), tree.prim_ids.end());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0, 1, 2}));
}

/// For every inner node, the box of each child's triangles, checked against its clip plane:
/// the invariant that makes a BIH correct, tested directly on a refitted tree.
BBox expect_planes_bound_children(const BihTree& tree, std::span<const TriangleVertices> leaves,
                                  std::uint32_t index) {
  const BihNode& node = tree.node(index);
  BBox box;
  if (node.is_leaf()) {
    for (std::uint32_t s = node.first_prim(); s < node.first_prim() + node.prim_count(); ++s)
      box.extend(leaves[s].a).extend(leaves[s].b).extend(leaves[s].c);
    return box;
  }
  const BBox left = expect_planes_bound_children(tree, leaves, node.left_child());
  const BBox right = expect_planes_bound_children(tree, leaves, node.right_child());
  EXPECT_EQ(node.clip_left(), left.max[node.axis()]) << "node " << index;
  EXPECT_EQ(node.clip_right(), right.min[node.axis()]) << "node " << index;
  return box.extend(left).extend(right);
}

TEST(BihTree, RefitKeepsTheTreeAndMovesItsPlanes) {
  const auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  BihConfig uncut;  // the cuts are decided afresh every frame (empty_space_cuts_test.cpp)
  uncut.cuts.max_cuts_per_node = 0;
  RefitStrategy refit(*doll, uncut);
  refit.prepare(3.0f);
  const std::uint32_t nodes = refit.tree().node_count;
  refit.prepare(3.25f);  // a small step: refitted, not rebuilt
  ASSERT_EQ(refit.rebuilds(), 1u);
  EXPECT_EQ(refit.tree().node_count, nodes);
  EXPECT_EQ(refit.frame_counters().nodes_built, 0u);
  std::vector<Vec3> positions(doll->vertex_count());
  const BBox bounds = doll->blend_positions(3.25f, positions);
  EXPECT_EQ(refit.tree().bounds, bounds);
  EXPECT_EQ(expect_planes_bound_children(refit.tree(), refit.leaf_triangles(), 0), bounds);
  for (std::uint32_t slot = 0; slot < refit.tree().prim_ids.size(); ++slot) {
    const Face& f = doll->faces()[refit.tree().prim_ids[slot]];
    ASSERT_EQ(refit.leaf_triangles()[slot].b, positions[f[1]]) << "slot " << slot;
  }
}

TEST(BihTree, RefitRebuildsOnlyWhenTheTreeHasLoosened) {
  // A still mesh never loosens its tree: one build, however many frames.
  const Animation still = test::make_sphere(20, 30);
  RefitStrategy calm(still, {});
  for (int frame = 0; frame < 8; ++frame) calm.prepare(0.0f);
  EXPECT_EQ(calm.rebuilds(), 1u);
  // Triangles that jump across the whole box between keyframes scatter every leaf's
  // triangles: the refitted tree is far looser than a new one, so it is rebuilt.
  const Animation chaos = test::make_triangle_soup(2000, 2, 2.0f, 9);
  RefitStrategy wild(chaos, {});
  wild.prepare(0.0f);
  wild.prepare(1.0f);
  EXPECT_EQ(wild.rebuilds(), 2u);
  EXPECT_EQ(wild.frame_counters().nodes_built, wild.tree().node_count);
}

TEST(BihTree, RefitRebuildsTheFirstFrameItsCostPassesTheThreshold) {
  // A shadow of refit's bookkeeping, kept here with the frame build's public functions: the
  // tree is refitted every frame and rebuilt on the first frame whose refitted cost exceeds
  // kRebuildGrowth times the cost it had when built. Small steps, so that the cost creeps up
  // and the frames near the threshold say where it is.
  const Animation soup = test::make_triangle_soup(3000, 3, 0.4f, 13);
  RefitStrategy refit(soup, {});
  BlendedFrame frame;
  BihTree shadow;
  BihBuildScratch scratch;
  EmptySpaceCutScratch cut_scratch;
  std::vector<TriangleVertices> triangles;
  double built_cost = 0.0;
  double highest_kept = 0.0, lowest_rebuilt = kInfinity;
  std::size_t rebuilds = 0;
  for (float time = 0.0f; time <= 2.0f; time += 0.03125f) {
    SCOPED_TRACE("T=" + std::to_string(time));
    frame.blend(soup, time);
    bool rebuild = rebuilds == 0;
    if (!rebuild) {
      const double ratio =
          refit_frame_bih(soup.faces(), frame, shadow, triangles, scratch) / built_cost;
      rebuild = ratio > RefitStrategy::kRebuildGrowth;
      if (rebuild)
        lowest_rebuilt = std::min(lowest_rebuilt, ratio);
      else
        highest_kept = std::max(highest_kept, ratio);
    }
    if (rebuild) {
      build_frame_bih(soup.faces(), frame, {}, shadow, scratch, triangles);
      built_cost = refit_frame_bih(soup.faces(), frame, shadow, triangles, scratch, false);
      ++rebuilds;
    }
    // Refit's cuts are decided afresh on every frame, rebuilt or not.
    add_empty_space_cuts(shadow, triangles, scratch, BihConfig{}.cuts, cut_scratch);
    refit.prepare(time);
    ASSERT_EQ(refit.rebuilds(), rebuilds);
    EXPECT_EQ(refit.frame_counters().nodes_built, rebuild ? shadow.node_count : 0u);
  }
  // The walk crossed the threshold more than once, and came close to it on both sides: a
  // threshold of 1.05 or 1.25 would have decided some of these frames otherwise.
  EXPECT_GE(rebuilds, 3u);
  EXPECT_GT(highest_kept, 1.05);
  EXPECT_LT(lowest_rebuilt, 1.25);
}

TEST(BihConfigLimits, MaxDepthBeyondTheTraversalStackIsRefused) {
  const Animation cube = test::make_cube();
  BihConfig deepest;
  deepest.max_depth = kMaxTraversalDepth;
  BihConfig too_deep;
  too_deep.max_depth = kMaxTraversalDepth + 1;
  for (const std::string_view name :
       {"eager", "lazy", "refit", "precomputed", "precomputed-sah", "auto"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(make_strategy(name, cube, deepest));
    const auto refused = make_strategy(name, cube, too_deep);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().message.find("max_depth " + std::to_string(kMaxTraversalDepth + 1)),
              std::string::npos)
        << refused.error().message;
  }
}

}  // namespace
}  // namespace bihrt
