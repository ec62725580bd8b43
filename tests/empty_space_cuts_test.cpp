// Empty-space cuts (empty_space_cuts.hpp), checked on their own terms: the cut tree is a valid
// BIH with the built tree's leaves, every cut is one the rule asks for and none it asks for is
// missing, traversal never enters a cut's empty side, and a cut tree returns exactly the hits
// of the same tree without cuts (t, triangle, u, v bit for bit). The lazy tree, which cuts each
// node as it builds it, is held to the same rule and to the eager step's cuts.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/bih/empty_space_cuts.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/bih/tree_stats.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/strategies.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

BihConfig without_cuts() {
  BihConfig config;
  config.cuts.max_cuts_per_node = 0;
  return config;
}

/// The default cuts, but above nodes of 5 triangles or more, leaves included. By default only
/// the nodes that split get cuts, and in a soup of small triangles those seldom overhang theirs:
/// the tests that check the cuts' machinery want many.
EmptySpaceCutConfig cuts_above_small_nodes() {
  EmptySpaceCutConfig cuts;
  cuts.min_triangles = 5;
  return cuts;
}

BBox box_of(const TriangleVertices& v) {
  return BBox::of_point(v.a).extend(v.b).extend(v.c);
}

/// A thin strip of `count` small triangles along the diagonal of the unit cube: every node of
/// the global heuristic's tree below the root has a region far wider than its triangles on
/// the axes it was not split on. With `copies` > 1 every triangle is there that many times,
/// so that the build partitions within the grid's finest cells.
Animation make_diagonal_strip(std::uint32_t count, std::uint32_t copies = 1) {
  std::vector<Vec3> positions;
  std::vector<Face> faces;
  for (std::uint32_t n = 0; n < count * copies; ++n) {
    const std::uint32_t i = n / copies;
    const float s = (float(i) + 0.5f) / float(count);
    const float w = 0.4f / float(count);
    const auto first = std::uint32_t(positions.size());
    positions.push_back({s, s, s});
    positions.push_back({s + w, s, s + w});
    positions.push_back({s, s + w, s});
    faces.push_back({first, first + 1, first + 2});
  }
  auto made = Animation::create(std::move(faces), {std::move(positions)});
  EXPECT_TRUE(made);
  return std::move(made).value();
}

/// Walks a cut tree and checks it against the rule of `config`, with the triangles' boxes of
/// the leaf slots: every cut is tight and asked for, every side the rule asks to cut is cut
/// (unless the node had its most cuts), the ordinary nodes' planes bound their children's
/// triangles exactly, and cuts' empty sides are empty leaves.
template <class Tree>
class CutChecker {
 public:
  /// `chosen`: the cuts were chosen for these triangles, so they follow the rule; otherwise
  /// they were chosen for other positions and only refitted (RefitStrategy), and must only be
  /// tight.
  CutChecker(const Tree& tree, std::span<const TriangleVertices> slots,
             const EmptySpaceCutConfig& config, bool chosen = true)
      : tree_(tree), slots_(slots), config_(config), chosen_(chosen) {}

  struct Subtree {
    BBox box;
    std::uint32_t triangles = 0;
  };

  /// Checks the subtree at `index`, whose region is `region`, and returns its triangles.
  Subtree check(std::uint32_t index, const BBox& region) {
    // The chain of cuts above the node, outermost first.
    std::vector<BihNode> chain;
    while (tree_.node(index).is_cut()) {
      const BihNode& cut = tree_.node(index);
      const std::uint32_t empty =
          cut.kept_child() == cut.left_child() ? cut.right_child() : cut.left_child();
      EXPECT_TRUE(tree_.node(empty).is_leaf()) << "node " << index;
      EXPECT_EQ(tree_.node(empty).prim_count(), 0u) << "node " << index;
      chain.push_back(cut);
      index = cut.kept_child();
      ++cuts;
    }
    const BihNode& node = tree_.node(index);
    BBox inner = region;
    for (const BihNode& cut : chain) {
      if (cut.kept_child() == cut.right_child())
        inner.min[cut.axis()] = cut.clip_right();
      else
        inner.max[cut.axis()] = cut.clip_left();
    }
    Subtree out;
    if (node.is_leaf()) {
      for (std::uint32_t s = node.first_prim(); s < node.first_prim() + node.prim_count(); ++s)
        out.box.extend(box_of(slots_[s]));
      out.triangles = node.prim_count();
      leaf_slots += node.prim_count();
    } else {
      EXPECT_FALSE(std::isinf(node.clip_left()) || std::isinf(node.clip_right()));
      const int axis = node.axis();
      BBox left_region = inner, right_region = inner;
      left_region.max[axis] = std::min(left_region.max[axis], node.clip_left());
      right_region.min[axis] = std::max(right_region.min[axis], node.clip_right());
      const Subtree left = check(node.left_child(), left_region);
      const Subtree right = check(node.right_child(), right_region);
      EXPECT_EQ(node.clip_left(), left.box.max[axis]) << "node " << index;
      EXPECT_EQ(node.clip_right(), right.box.min[axis]) << "node " << index;
      out.box = united(left.box, right.box);
      out.triangles = left.triangles + right.triangles;
    }
    expect_cuts_follow_the_rule(chain, region, out);
    return out;
  }

  std::size_t cuts = 0;
  std::size_t leaf_slots = 0;

 private:
  void expect_cuts_follow_the_rule(const std::vector<BihNode>& chain, const BBox& region,
                                   const Subtree& node) {
    if (node.triangles < config_.min_triangles) {
      EXPECT_TRUE(chain.empty()) << "a cut above " << node.triangles << " triangles";
      return;
    }
    EXPECT_LE(chain.size(), config_.max_cuts_per_node);
    bool cut_sides[3][2] = {};
    for (const BihNode& cut : chain) {
      const int a = cut.axis();
      const bool below = cut.kept_child() == cut.right_child();
      // Tight: the plane touches the triangles; asked for: the overhang it cuts is wide.
      const float plane = below ? cut.clip_right() : cut.clip_left();
      EXPECT_EQ(plane, below ? node.box.min[a] : node.box.max[a]);
      if (!chosen_) continue;
      const float overhang =
          below ? node.box.min[a] - region.min[a] : region.max[a] - node.box.max[a];
      EXPECT_GT(overhang, config_.min_overhang * (region.max[a] - region.min[a]));
      EXPECT_FALSE(cut_sides[a][below]) << "two cuts on one side";
      cut_sides[a][below] = true;
    }
    if (!chosen_ || chain.size() == config_.max_cuts_per_node) return;
    for (int a = 0; a < 3; ++a) {
      const float limit = config_.min_overhang * (region.max[a] - region.min[a]);
      EXPECT_TRUE(cut_sides[a][1] || !(node.box.min[a] - region.min[a] > limit)) << "axis " << a;
      EXPECT_TRUE(cut_sides[a][0] || !(region.max[a] - node.box.max[a] > limit)) << "axis " << a;
    }
  }

  const Tree& tree_;
  std::span<const TriangleVertices> slots_;
  const EmptySpaceCutConfig& config_;
  bool chosen_;
};

/// The strategy's tree checked by CutChecker; returns the number of cuts.
std::size_t expect_valid_cut_tree(const EagerStrategy& eager, const EmptySpaceCutConfig& config,
                                  bool chosen = true) {
  const BihTree& tree = eager.tree();
  CutChecker checker(tree, eager.leaf_triangles(), config, chosen);
  const auto all = checker.check(0, tree.bounds);
  EXPECT_EQ(all.triangles, tree.prim_ids.size());
  EXPECT_EQ(checker.leaf_slots, tree.prim_ids.size());
  EXPECT_EQ(all.box, tree.bounds);
  return checker.cuts;
}

/// As above, for the whole lazy tree of `animation` at `time`, its leaves' triangles blended
/// here rather than taken from what the tree copied.
std::size_t expect_valid_cut_tree(const LazyStrategy& lazy, const Animation& animation, float time,
                                  const EmptySpaceCutConfig& config) {
  const LazyBih& tree = lazy.tree();
  tree.build_all();
  std::vector<Vec3> positions(animation.vertex_count());
  animation.blend_positions(time, positions);
  std::vector<TriangleVertices> slots;
  for (std::uint32_t prim : tree.prim_ids()) {
    const Face& f = animation.faces()[prim];
    slots.push_back({positions[f[0]], positions[f[1]], positions[f[2]]});
  }
  CutChecker checker(tree, slots, config);
  const auto all = checker.check(0, tree.bounds());
  EXPECT_EQ(all.triangles, tree.prim_ids().size());
  EXPECT_EQ(checker.leaf_slots, tree.prim_ids().size());
  return checker.cuts;
}

/// The leaves' ranges and the nodes' planes in tree order, with or without the cuts, whatever
/// slots the nodes sit in.
template <class Tree>
void describe(const Tree& tree, std::uint32_t index, bool cuts, std::string& out) {
  for (; tree.node(index).is_cut(); index = tree.node(index).kept_child()) {
    const BihNode& cut = tree.node(index);
    if (cuts)
      for (const std::string& part :
           {std::string("cut "), std::to_string(cut.axis()),
            std::to_string(std::bit_cast<std::uint32_t>(cut.clip_left())),
            std::to_string(std::bit_cast<std::uint32_t>(cut.clip_right()))})
        out.append(part).append(" ");
  }
  const BihNode& node = tree.node(index);
  if (node.is_leaf()) {
    out.append("[").append(std::to_string(node.first_prim())).append(" ");
    out.append(std::to_string(node.prim_count())).append("]");
    return;
  }
  for (const std::string& part : {std::string("("), std::to_string(node.axis()),
                                  std::to_string(std::bit_cast<std::uint32_t>(node.clip_left())),
                                  std::to_string(std::bit_cast<std::uint32_t>(node.clip_right()))})
    out.append(part).append(" ");
  describe(tree, node.left_child(), cuts, out);
  describe(tree, node.right_child(), cuts, out);
  out += ")";
}

template <class Tree>
std::string describe_without_cuts(const Tree& tree) {
  std::string out;
  describe(tree, 0, false, out);
  return out;
}

template <class Tree>
std::string describe_with_cuts(const Tree& tree) {
  std::string out;
  describe(tree, 0, true, out);
  return out;
}

TEST(EmptySpaceCuts, ADiagonalStripIsCutAndItsCostFalls) {
  const Animation strip = make_diagonal_strip(4000);
  EagerStrategy cut(strip, {});
  cut.prepare(0.0f);
  EagerStrategy uncut(strip, without_cuts());
  uncut.prepare(0.0f);
  const std::size_t cuts = expect_valid_cut_tree(cut, BihConfig{}.cuts);
  // Every inner node below the root overhangs by about half its region on two axes.
  EXPECT_GT(cuts, uncut.tree().node_count / 4);
  const TreeStats with = compute_tree_stats(cut.tree(), cut.tree().bounds);
  const TreeStats without = compute_tree_stats(uncut.tree(), uncut.tree().bounds);
  EXPECT_EQ(with.cuts, cuts);
  EXPECT_EQ(without.cuts, 0u);
  EXPECT_EQ(with.leaves, without.leaves);
  EXPECT_EQ(with.nodes, without.nodes + 2 * cuts);
  EXPECT_EQ(with.mean_leaf_size, without.mean_leaf_size);
  EXPECT_LT(with.sah_cost, 0.5 * without.sah_cost);
  EXPECT_EQ(describe_without_cuts(cut.tree()), describe_without_cuts(uncut.tree()));
}

TEST(EmptySpaceCuts, EagerCutsAFrameOnlyAfterAFrameOfEnoughRays) {
  const Animation soup = test::make_triangle_soup(3000, 3, 0.2f, 23);
  BihConfig config;
  config.cuts = cuts_above_small_nodes();
  EagerStrategy eager(soup, config);
  eager.prepare(0.0f);
  EXPECT_TRUE(eager.cut_this_frame());  // nothing to go by yet
  EXPECT_GT(compute_tree_stats(eager.tree(), eager.tree().bounds).cuts, 0u);
  const std::uint32_t per_triangle = BihConfig{}.cuts.min_rays_per_triangle;
  ASSERT_GT(per_triangle, 1u);
  // Batches of fewer rays than that per triangle: the next frame's tree has no cuts.
  const std::vector<Ray> few = test::make_test_rays(soup, 0.0f, soup.triangle_count(), 5);
  std::vector<Hit> hits(few.size());
  eager.intersect_batch(few, hits);
  eager.prepare(1.0f);
  EXPECT_FALSE(eager.cut_this_frame());
  EXPECT_EQ(compute_tree_stats(eager.tree(), eager.tree().bounds).cuts, 0u);
  // Enough of them, counting occlusion batches too: the next frame's is cut.
  std::vector<std::uint8_t> occluded(few.size());
  for (std::uint32_t i = 0; i + 1 < per_triangle; ++i) eager.occluded_batch(few, occluded);
  eager.intersect_batch(few, hits);
  eager.prepare(2.0f);
  EXPECT_TRUE(eager.cut_this_frame());
  EXPECT_GT(expect_valid_cut_tree(eager, cuts_above_small_nodes()), 0u);
  // No batch at all, as after idling under auto: nothing to go by, so cut.
  eager.intersect_batch(few, hits);
  eager.prepare(2.5f);
  ASSERT_FALSE(eager.cut_this_frame());
  eager.prepare(3.0f);
  EXPECT_TRUE(eager.cut_this_frame());
  // Unless a caller says how many rays to expect (auto, after idling): few, uncut; enough, cut.
  eager.expect_rays(few.size());
  eager.prepare(3.5f);
  EXPECT_FALSE(eager.cut_this_frame());
  eager.expect_rays(std::size_t(per_triangle) * soup.triangle_count());
  eager.prepare(4.0f);
  EXPECT_TRUE(eager.cut_this_frame());
  // A frame's own batches count before the expectation, which lasts one frame.
  eager.expect_rays(few.size());
  for (std::uint32_t i = 0; i < per_triangle; ++i) eager.intersect_batch(few, hits);
  eager.prepare(4.5f);
  EXPECT_TRUE(eager.cut_this_frame());
  eager.expect_rays(few.size());
  eager.prepare(5.0f);
  ASSERT_FALSE(eager.cut_this_frame());
  eager.prepare(5.5f);
  EXPECT_TRUE(eager.cut_this_frame());
  // 0: every frame.
  BihConfig always;
  always.cuts.min_rays_per_triangle = 0;
  EagerStrategy every(soup, always);
  every.prepare(0.0f);
  every.prepare(1.0f);
  EXPECT_TRUE(every.cut_this_frame());
}

TEST(EmptySpaceCuts, TreesFollowTheRuleAndKeepTheirLeaves) {
  const Animation soup = test::make_triangle_soup(6000, 2, 0.2f, 17);
  const auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  for (const Animation* animation : {&soup, &*doll}) {
    for (const EmptySpaceCutConfig& cuts :
         {cuts_above_small_nodes(), EmptySpaceCutConfig{0.1f, 1, 2, 8},
          EmptySpaceCutConfig{0.5f, 6, 1, 0}}) {
      BihConfig config;
      config.cuts = cuts;
      EagerStrategy cut(*animation, config);
      cut.prepare(0.5f);
      EagerStrategy uncut(*animation, without_cuts());
      uncut.prepare(0.5f);
      EXPECT_GT(expect_valid_cut_tree(cut, cuts), 0u);
      EXPECT_EQ(cut.tree().prim_ids, uncut.tree().prim_ids);
      EXPECT_EQ(describe_without_cuts(cut.tree()), describe_without_cuts(uncut.tree()));
    }
  }
}

TEST(EmptySpaceCuts, TheBuildsFactsGiveTheCutsOfTheirOwnPass) {
  // Eager cuts its tree from the facts the sorted walk left behind; cutting the uncut tree
  // from its leaves' triangles alone must give the same tree, subtrees built by partitioning
  // (the duplicates of the second strip) included.
  const auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  const Animation duplicates = make_diagonal_strip(500, 9);
  for (const Animation* animation : {&*doll, &duplicates})
    for (SplitHeuristic heuristic : {SplitHeuristic::kGlobal, SplitHeuristic::kSah}) {
      BihConfig config;
      config.heuristic = heuristic;  // SAH trees are built by partitioning, with no facts
      EagerStrategy cut(*animation, config);
      cut.prepare(0.0f);
      config.cuts.max_cuts_per_node = 0;
      EagerStrategy uncut(*animation, config);
      uncut.prepare(0.0f);
      BihTree tree = uncut.tree();
      EmptySpaceCutScratch scratch;
      add_empty_space_cuts(tree, uncut.leaf_triangles(), BihConfig{}.cuts, scratch);
      EXPECT_GT(compute_tree_stats(tree, tree.bounds).cuts, 0u);
      EXPECT_EQ(describe_with_cuts(tree), describe_with_cuts(cut.tree()));
      EXPECT_EQ(tree.node_count, cut.tree().node_count);
    }
}

TEST(EmptySpaceCuts, TheLazyTreeMakesEagersCutsAsItBuilds) {
  // Cut node by node as it is built, the lazy tree follows the rule and makes the eager step's
  // cuts, cut for cut; without them it is the tree it was (--max-cuts 0).
  const Animation soup = test::make_triangle_soup(6000, 2, 0.2f, 17);
  const Animation strip = make_diagonal_strip(3000);
  const Animation duplicates = make_diagonal_strip(500, 9);
  const auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  for (const Animation* animation : {&soup, &strip, &duplicates, &*doll}) {
    for (const EmptySpaceCutConfig& cuts :
         {cuts_above_small_nodes(), EmptySpaceCutConfig{0.1f, 1, 2, 8},
          EmptySpaceCutConfig{0.5f, 6, 1, 0}}) {
      SCOPED_TRACE("max cuts " + std::to_string(cuts.max_cuts_per_node));
      BihConfig config;
      config.cuts = cuts;
      config.parallel_threshold = 500;  // cuts above the nodes built by prepare() too
      const float time = 0.5f * animation->duration();
      LazyStrategy lazy(*animation, config);
      lazy.prepare(time);
      EagerStrategy eager(*animation, config);
      eager.prepare(time);
      LazyStrategy uncut(*animation, without_cuts());
      uncut.prepare(time);
      EXPECT_GT(expect_valid_cut_tree(lazy, *animation, time, cuts), 0u);
      EXPECT_EQ(describe_with_cuts(lazy.tree()), describe_with_cuts(eager.tree()));
      EXPECT_EQ(lazy.frame_counters().nodes_built, eager.tree().node_count);
      EXPECT_EQ(describe_without_cuts(lazy.tree()), describe_without_cuts(uncut.tree()));
      EXPECT_EQ(compute_tree_stats(lazy.tree(), lazy.tree().bounds()).sah_cost,
                compute_tree_stats(eager.tree(), eager.tree().bounds).sah_cost);
    }
  }
}

TEST(EmptySpaceCuts, CuttingACutTreeAgainChangesNothing) {
  const auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  EagerStrategy eager(*doll, {});
  eager.prepare(2.0f);
  BihTree tree = eager.tree();
  EmptySpaceCutScratch scratch;
  add_empty_space_cuts(tree, eager.leaf_triangles(), BihConfig{}.cuts, scratch);
  EXPECT_EQ(tree.node_count, eager.tree().node_count);
  EXPECT_GT(compute_tree_stats(tree, tree.bounds).cuts, 0u);
  EXPECT_EQ(describe_with_cuts(tree), describe_with_cuts(eager.tree()));
}

TEST(EmptySpaceCuts, RefittedTreesKeepTheirCutsUntilTheyLoosen) {
  // The hand loosens a refitted tree by kRecutGrowth within 7 keyframes.
  const auto hand = make_builtin_animation("hand");
  ASSERT_TRUE(hand);
  RefitStrategy refit(*hand, {});
  refit.prepare(0.0f);
  ASSERT_EQ(refit.cut_choices(), 1u);
  bool kept = false, chosen = false;
  for (int step = 1; step <= 40 && !(kept && chosen); ++step) {
    const std::size_t before = refit.cut_choices();
    refit.prepare(0.5f * float(step));
    SCOPED_TRACE("step " + std::to_string(step));
    if (refit.cut_choices() == before) {
      // Refitted with the tree, tight on their triangles, but chosen for other positions.
      kept = true;
      EXPECT_GT(expect_valid_cut_tree(refit, BihConfig{}.cuts, false), 0u);
      continue;
    }
    chosen = true;
    EXPECT_GT(expect_valid_cut_tree(refit, BihConfig{}.cuts), 0u);
    // Cut from the facts the refit left behind, as a pass of its own would cut it.
    BihTree tree = refit.tree();
    EmptySpaceCutScratch scratch;
    add_empty_space_cuts(tree, refit.leaf_triangles(), BihConfig{}.cuts, scratch);
    EXPECT_EQ(describe_with_cuts(tree), describe_with_cuts(refit.tree()));
  }
  EXPECT_TRUE(kept);
  EXPECT_TRUE(chosen);
}

/// A node source that counts the nodes traversal fetches.
struct CountingNodes {
  const BihTree& tree;
  mutable std::size_t fetched = 0;
  const BihNode& node(std::uint32_t index) const {
    ++fetched;
    return tree.node(index);
  }
};

TEST(EmptySpaceCuts, TraversalNeverEntersTheEmptySide) {
  // One leaf of two triangles in the cube's corner [0, 0.2]^3, under cuts on all six sides of
  // the unit cube's region.
  BihTree tree;
  tree.bounds = {{0, 0, 0}, {1, 1, 1}};
  tree.prim_ids = {0, 1};
  tree.nodes.resize(13);
  std::uint32_t slot = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const std::uint32_t pair = 2 * std::uint32_t(axis) * 2 + 1;
    tree.nodes[slot] = BihNode::cut_below(axis, pair, 0.0f);
    tree.nodes[pair] = BihNode::leaf(0, 0);
    tree.nodes[pair + 1] = BihNode::cut_above(axis, pair + 2, 0.2f);
    tree.nodes[pair + 3] = BihNode::leaf(0, 0);
    slot = pair + 2;
  }
  tree.nodes[slot] = BihNode::leaf(0, 2);
  tree.node_count = tree.node_slots = 13;
  ASSERT_EQ(compute_tree_stats(tree, tree.bounds).cuts, 6u);

  // Directions with every sign, zero components of both signs, and origins on the planes.
  const float signed_values[] = {1.0f, -1.0f, 0.0f, -0.0f, 0.3f, -0.7f};
  const Vec3 origins[] = {{0.1f, 0.1f, 0.1f}, {0.0f, 0.2f, 0.0f},  {2.0f, -1.0f, 0.5f},
                          {0.2f, 0.2f, 0.2f}, {-3.0f, 0.1f, 0.1f}, {0.5f, 0.5f, 0.5f}};
  std::size_t rays = 0, leaves_reached = 0;
  for (const Vec3& origin : origins)
    for (float x : signed_values)
      for (float y : signed_values)
        for (float z : signed_values) {
          const Ray ray{origin, {x, y, z}};
          float tmax = ray.tmax;
          CountingNodes nodes{tree};
          traverse_bih(nodes, tree.bounds, ray, tmax,
                       [&](std::uint32_t, std::uint32_t count, float&) {
                         EXPECT_EQ(count, 2u) << "an empty leaf was entered";
                         ++leaves_reached;
                         return false;
                       });
          // Down the chain only: six cuts and at most the leaf.
          EXPECT_LE(nodes.fetched, 7u);
          ++rays;
        }
  EXPECT_GT(leaves_reached, rays / 8);
}

/// Every hit and occlusion answer of two strategies on the same rays, bit for bit.
void expect_same_hits(const Strategy& a, const Strategy& b, const std::vector<Ray>& rays) {
  std::size_t hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Hit x = a.intersect(rays[i]), y = b.intersect(rays[i]);
    ASSERT_EQ(std::bit_cast<std::uint32_t>(x.t), std::bit_cast<std::uint32_t>(y.t)) << "ray " << i;
    ASSERT_EQ(x.prim, y.prim) << "ray " << i;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(x.u), std::bit_cast<std::uint32_t>(y.u)) << "ray " << i;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(x.v), std::bit_cast<std::uint32_t>(y.v)) << "ray " << i;
    ASSERT_EQ(a.occluded(rays[i]), b.occluded(rays[i])) << "ray " << i;
    hits += x.found();
  }
  EXPECT_GT(hits, rays.size() / 10);
}

TEST(EmptySpaceCuts, CutTreesGiveTheHitsOfUncutOnes) {
  const Animation soup = test::make_triangle_soup(4000, 3, 0.2f, 5);
  const Animation strip = make_diagonal_strip(3000);
  const auto hand = make_builtin_animation("hand");
  ASSERT_TRUE(hand);
  for (const Animation* animation : {&soup, &strip, &*hand}) {
    for (std::string_view name : {"eager", "refit", "lazy", "precomputed", "precomputed-sah"}) {
      SCOPED_TRACE(std::string(name));
      auto cut = make_strategy(name, *animation, {});
      auto uncut = make_strategy(name, *animation, without_cuts());
      ASSERT_TRUE(cut && uncut);
      for (float time : {0.0f, 0.4f * animation->duration(), animation->duration()}) {
        (*cut)->prepare(time);
        (*uncut)->prepare(time);
        expect_same_hits(**cut, **uncut, test::make_test_rays(*animation, time, 3000, 8));
      }
    }
  }
}

}  // namespace
}  // namespace bihrt
