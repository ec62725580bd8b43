// Every BIH strategy against the brute-force reference, on scenes made here: random moving
// triangles, closed meshes, and geometry chosen to break trees (degenerate, planar, duplicate,
// tiny, huge, axis-parallel rays).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/brute_force.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

using test::kTreeStrategies;

std::unique_ptr<Strategy> make(std::string_view name, const Animation& animation,
                               const BihConfig& config = {}) {
  auto made = make_strategy(name, animation, config);
  if (!made) ADD_FAILURE() << made.error().message;
  return std::move(made).value();
}

/// Every tree strategy at each time gives the reference's hits on `rays_per_time` rays.
void expect_all_strategies_match(const Animation& animation, std::vector<float> times,
                                 std::size_t rays_per_time, const BihConfig& config = {}) {
  test::expect_tree_strategies_match_reference(animation, times, rays_per_time, 0.1f, config);
}

TEST(BihStrategies, MovingTriangleSoupMatchesBruteForce) {
  const Animation soup = test::make_triangle_soup(3000, 5, 0.2f, 11);
  expect_all_strategies_match(soup, {0.0f, 0.37f, 1.5f, 2.999f, 4.0f}, 4000);
}

TEST(BihStrategies, ClosedSphereMatchesBruteForce) {
  const Animation sphere = test::make_sphere(40, 60, 1.0f, 3);
  expect_all_strategies_match(sphere, {0.0f, 0.5f, 1.25f, 1.75f, 2.0f}, 4000);
}

TEST(BihStrategies, LeafSizeOneAndLargeLeavesMatchBruteForce) {
  const Animation soup = test::make_triangle_soup(1500, 3, 0.1f, 5);
  BihConfig tiny_leaves;
  tiny_leaves.max_leaf_size = tiny_leaves.sah_max_leaf_size = 1;
  expect_all_strategies_match(soup, {0.0f, 1.3f}, 2000, tiny_leaves);
  BihConfig big_leaves;
  big_leaves.max_leaf_size = big_leaves.sah_max_leaf_size = 32;
  big_leaves.max_depth = 6;
  expect_all_strategies_match(soup, {0.7f, 2.0f}, 2000, big_leaves);
}

TEST(BihStrategies, WatertightOnSharedEdgesAndVertices) {
  const Animation sphere = test::make_sphere(24, 32);
  const auto positions = sphere.keyframe(0);
  const Vec3 inside{0.013f, -0.021f, 0.007f};
  for (std::string_view name : kTreeStrategies) {
    auto strategy = make(name, sphere);
    strategy->prepare(0.0f);
    int misses = 0;
    for (const Face& f : sphere.faces())
      for (const Vec3& target : {positions[f[0]], (positions[f[0]] + positions[f[1]]) * 0.5f,
                                 (positions[f[1]] + positions[f[2]]) * 0.5f}) {
        misses += !strategy->intersect(Ray{inside, target - inside}).found();
        // And from outside, aimed through the same point.
        const Vec3 outside = target * 3.0f + Vec3{0.1f, 0.2f, 0.3f};
        misses += !strategy->intersect(Ray{outside, target - outside}).found();
      }
    EXPECT_EQ(misses, 0) << name;
  }
}

// --- geometry chosen to break trees ---------------------------------------------------------

Animation must(Result<Animation> result) {
  EXPECT_TRUE(result) << (result ? "" : result.error().message);
  return std::move(result).value();
}

/// A grid of triangles in the plane z = 0 (all boxes flat along z).
Animation make_planar_grid(int n, float scale) {
  std::vector<Vec3> v;
  std::vector<Face> f;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) v.push_back(Vec3{float(x), float(y), 0.0f} * scale);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const auto i = std::uint32_t(y * (n + 1) + x);
      f.push_back({i, i + 1, i + std::uint32_t(n) + 2});
      f.push_back({i, i + std::uint32_t(n) + 2, i + std::uint32_t(n) + 1});
    }
  return must(Animation::create(std::move(f), {v}));
}

TEST(BihHardGeometry, AllTrianglesInOneAxisParallelPlane) {
  expect_all_strategies_match(make_planar_grid(40, 0.1f), {0.0f}, 4000);
}

TEST(BihHardGeometry, TinyAndHugeMeshes) {
  for (float scale : {1e-4f, 1e4f}) {
    const Animation soup = test::make_triangle_soup(800, 2, 0.1f, 3);
    std::vector<std::vector<Vec3>> frames;
    for (std::size_t k = 0; k < soup.keyframe_count(); ++k) {
      frames.emplace_back(soup.keyframe(k).begin(), soup.keyframe(k).end());
      for (Vec3& p : frames.back()) p *= scale;
    }
    const Animation scaled = must(Animation::create(
        std::vector<Face>(soup.faces().begin(), soup.faces().end()), std::move(frames)));
    expect_all_strategies_match(scaled, {0.0f, 0.5f, 1.0f}, 2000);
  }
}

// A mesh 1e-37 thick: the global grid's 4096 cells over that extent are more per unit than a
// float holds, and a centre's cell was NaN, an index out of its table (gltf_fuzzer, a skinned
// mesh 1e-40 thick). Rays through the slab along z, well-conditioned, must find brute force's
// hits; rays grazing it at 1e-37 are beyond what the trees promise (README, fuzzing).
TEST(BihHardGeometry, ThinnerThanTheGridsCellsCanCount) {
  const Animation soup = test::make_triangle_soup(800, 2, 0.1f, 3);
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < soup.keyframe_count(); ++k) {
    frames.emplace_back(soup.keyframe(k).begin(), soup.keyframe(k).end());
    for (Vec3& p : frames.back()) {
      p.z *= 1e-37f;
      if (std::fpclassify(p.z) == FP_SUBNORMAL) p.z = 0.0f;  // thin, not subnormal
    }
  }
  const Animation thin = must(Animation::create(
      std::vector<Face>(soup.faces().begin(), soup.faces().end()), std::move(frames)));
  const std::vector<Ray> rays = test::make_z_grid_rays(thin, 30);
  for (float time : {0.0f, 0.5f, 1.0f})
    EXPECT_GT(test::expect_tree_strategies_answer_as_brute_force(thin, time, rays),
              rays.size() / 4);
}

// Coordinates near the largest float: doubled for the grid they are infinite, and a centre's
// cell was NaN (md2_fuzzer). Every strategy builds and traces; what it hits so far out is not
// held to brute force (README, fuzzing), but a hit must be a triangle of the mesh.
TEST(BihHardGeometry, CoordinatesNearTheLargestFloat) {
  const Animation soup = test::make_triangle_soup(300, 2, 0.1f, 7);
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < soup.keyframe_count(); ++k) {
    frames.emplace_back(soup.keyframe(k).begin(), soup.keyframe(k).end());
    frames.back()[0] = {-2.5e38f, 1.5e17f, -5e17f};
    frames.back()[1] = {2.5e38f, -2.5e38f, 3e38f};
  }
  const Animation huge = must(Animation::create(
      std::vector<Face>(soup.faces().begin(), soup.faces().end()), std::move(frames)));
  const std::vector<Ray> rays = test::make_z_grid_rays(huge, 10);
  for (std::string_view name : test::kTreeStrategies) {
    auto made = make_strategy(name, huge);
    ASSERT_TRUE(made) << name;
    for (float time : {0.0f, 0.5f, 1.0f}) {
      (*made)->prepare(time);
      for (const Ray& ray : rays) {
        const Hit hit = (*made)->intersect(ray);
        EXPECT_TRUE(!hit.found() || hit.prim < huge.triangle_count()) << name;
      }
    }
  }
}

TEST(BihHardGeometry, DegenerateAndDuplicateTriangles) {
  const Animation soup = test::make_triangle_soup(500, 2, 0.05f, 9);
  std::vector<Face> faces(soup.faces().begin(), soup.faces().end());
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < 2; ++k)
    frames.emplace_back(soup.keyframe(k).begin(), soup.keyframe(k).end());
  const std::size_t original = faces.size();
  for (std::size_t i = 0; i < original; i += 3) {
    faces.push_back(faces[i]);                                 // coincident duplicate
    faces.push_back({faces[i][0], faces[i][0], faces[i][1]});  // zero-area: a segment
    faces.push_back({faces[i][2], faces[i][2], faces[i][2]});  // zero-area: a point
  }
  // Fifty copies of one triangle: identical boxes and centres that no plane can separate.
  for (int copy = 0; copy < 50; ++copy) faces.push_back(faces[1]);
  const Animation hard = must(Animation::create(std::move(faces), std::move(frames)));
  expect_all_strategies_match(hard, {0.0f, 0.4f, 1.0f}, 3000);
}

TEST(BihHardGeometry, SingleTriangle) {
  const Animation one = must(Animation::create({{0, 1, 2}}, {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}));
  for (std::string_view name : kTreeStrategies) {
    auto strategy = make(name, one);
    strategy->prepare(0.0f);
    EXPECT_TRUE(strategy->intersect(Ray{{0.2f, 0.2f, 1.0f}, {0, 0, -1}}).found()) << name;
    EXPECT_FALSE(strategy->intersect(Ray{{0.8f, 0.8f, 1.0f}, {0, 0, -1}}).found()) << name;
    // Exactly on an edge and a vertex.
    EXPECT_TRUE(strategy->intersect(Ray{{0.5f, 0.0f, 1.0f}, {0, 0, -1}}).found()) << name;
    EXPECT_TRUE(strategy->intersect(Ray{{0.0f, 0.0f, 1.0f}, {0, 0, -1}}).found()) << name;
  }
}

TEST(BihHardGeometry, RaysParallelToSplitPlanesAndZeroDirectionComponents) {
  // Unit cubes on a grid: every split plane is a cube face, and axis-parallel rays run along
  // those planes and through the gaps between them.
  std::vector<Vec3> v;
  std::vector<Face> f;
  const Animation cube = test::make_cube();
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) {
        const auto base = std::uint32_t(v.size());
        for (const Vec3& p : cube.keyframe(0))
          v.push_back(p + Vec3{float(2 * x), float(2 * y), float(2 * z)});
        for (const Face& face : cube.faces())
          f.push_back({face[0] + base, face[1] + base, face[2] + base});
      }
  const Animation grid = must(Animation::create(f, {v}));
  std::vector<Ray> rays;
  for (int axis = 0; axis < 3; ++axis)
    for (float a = -0.5f; a <= 8.0f; a += 0.25f)
      for (float b = -0.5f; b <= 8.0f; b += 0.25f) {
        Ray ray;
        ray.origin = Vec3{-5.0f};
        ray.origin[(axis + 1) % 3] = a;
        ray.origin[(axis + 2) % 3] = b;
        ray.direction = Vec3{0.0f};
        ray.direction[axis] = 1.0f;
        rays.push_back(ray);
        ray.origin[axis] = 20.0f;
        ray.direction[axis] = -1.0f;
        rays.push_back(ray);
      }
  const auto expected = test::reference_hits(grid, 0.0f, rays);
  for (std::string_view name : kTreeStrategies) {
    auto strategy = make(name, grid);
    strategy->prepare(0.0f);
    const auto a = test::compare_hits(grid, 0.0f, *strategy, rays, expected);
    EXPECT_TRUE(a.perfect()) << name << ": " << a.first_failure;
    EXPECT_GT(a.hits, rays.size() / 4);
  }
}

// --- strategies against each other ----------------------------------------------------------

TEST(BihStrategies, EagerAndLazyGiveIdenticalHits) {
  const Animation soup = test::make_triangle_soup(4000, 4, 0.3f, 21);
  BihConfig every_frame_cut;  // as the lazy tree is, for the node counts below
  every_frame_cut.cuts.min_rays_per_triangle = 0;
  EagerStrategy eager(soup, every_frame_cut);
  LazyStrategy lazy(soup, {});
  for (float time : {0.0f, 0.8f, 2.5f, 3.0f}) {
    eager.prepare(time);
    lazy.prepare(time);
    for (const Ray& ray : test::make_test_rays(soup, time, 3000, 77)) {
      const Hit a = eager.intersect(ray), b = lazy.intersect(ray);
      ASSERT_EQ(a.prim, b.prim);
      ASSERT_EQ(a.t, b.t);
      ASSERT_EQ(a.u, b.u);
      ASSERT_EQ(a.v, b.v);
    }
    EXPECT_LT(lazy.frame_counters().nodes_built, eager.frame_counters().nodes_built + 1);
  }
}

TEST(BihStrategies, LazyBuildsOnlyWhatRaysReach) {
  const Animation soup = test::make_triangle_soup(4000, 1, 0.0f, 2);
  LazyStrategy lazy(soup, {});
  EagerStrategy eager(soup, {});  // the lazy tree expands to eager's, cuts included
  lazy.prepare(0.0f);
  eager.prepare(0.0f);
  EXPECT_EQ(lazy.frame_counters().nodes_built, 0u);
  // One ray through a corner of the box builds a path, not the tree.
  lazy.intersect(Ray{{-2.0f, -2.0f, -2.0f}, {1.0f, 0.9f, 1.1f}});
  const std::size_t after_one_ray = lazy.frame_counters().nodes_built;
  EXPECT_GT(after_one_ray, 0u);
  EXPECT_LT(after_one_ray, eager.tree().node_count / 4);
  lazy.tree().build_all();
  EXPECT_EQ(lazy.frame_counters().nodes_built, eager.tree().node_count);
  EXPECT_EQ(lazy.frame_counters().prims_in_leaves, soup.triangle_count());
}

/// Triangles under node `index` of a built tree.
std::uint32_t subtree_size(const BihTree& tree, std::uint32_t index) {
  const BihNode& node = tree.node(index);
  return node.is_leaf()
             ? node.prim_count()
             : subtree_size(tree, node.left_child()) + subtree_size(tree, node.right_child());
}

/// Nodes of `tree` over more than `threshold` triangles, each cut above one counted with its
/// empty leaf (the lazy tree builds the two with the node).
std::size_t nodes_larger_than(const BihTree& tree, std::uint32_t index, std::uint32_t threshold) {
  const BihNode& node = tree.node(index);
  if (node.is_leaf() || subtree_size(tree, index) <= threshold) return 0;
  if (node.is_cut()) return 2 + nodes_larger_than(tree, node.kept_child(), threshold);
  return 1 + nodes_larger_than(tree, node.left_child(), threshold) +
         nodes_larger_than(tree, node.right_child(), threshold);
}

TEST(BihStrategies, LazyBuildsTheTopOfItsTreeBeforeTheRays) {
  // prepare() builds exactly the nodes of more than parallel_threshold triangles with their
  // cuts (the lazy tree is eager's, node for node, so eager's tree says which those are), and
  // no leaf.
  const Animation soup = test::make_triangle_soup(6000, 1, 0.0f, 5);
  for (std::uint32_t max_cuts : {0u, 3u}) {
    BihConfig config;
    config.parallel_threshold = 1000;
    config.cuts.max_cuts_per_node = max_cuts;
    LazyStrategy lazy(soup, config);
    lazy.prepare(0.0f);
    EagerStrategy eager(soup, config);
    eager.prepare(0.0f);
    const std::size_t large = nodes_larger_than(eager.tree(), 0, config.parallel_threshold);
    EXPECT_GE(large, 7u);  // the root and at least two levels below it
    EXPECT_EQ(lazy.frame_counters().nodes_built, large);
    EXPECT_EQ(lazy.frame_counters().prims_in_leaves, 0u);
  }
}

TEST(BihStrategies, HeavilyCutTreesMatchBruteForce) {
  // Cuts on every side the rule allows, above nodes down to one triangle: the lazy tree makes
  // them as rays arrive, the others after their builds.
  BihConfig config;
  config.cuts = {0.05f, 6, 1};
  const Animation soup = test::make_triangle_soup(3000, 3, 0.3f, 41);
  expect_all_strategies_match(soup, {0.0f, 0.7f, 2.0f}, 2000, config);
  const Animation sphere = test::make_sphere(24, 32, 1.0f, 3);
  expect_all_strategies_match(sphere, {0.0f, 1.5f}, 2000, config);
}

TEST(BihStrategies, PrecomputedTreesTraceASnapshotAfterABusyFrameWithTheSameHits) {
  const Animation soup = test::make_triangle_soup(150, 3, 0.3f, 7);
  BihConfig together;
  together.still_parts = StillParts::kTogether;
  for (std::string_view name : {"precomputed", "precomputed-sah"}) {
    auto made = make_strategy(name, soup, together);
    ASSERT_TRUE(made) << made.error().message;
    auto* precomputed = dynamic_cast<PrecomputedStrategy*>(made->get());
    ASSERT_NE(precomputed, nullptr) << name;
    for (const float time : {0.0f, 0.6f, 1.25f, 2.0f}) {
      BruteForceStrategy reference(soup);
      reference.prepare(time);
      // Enough rays for a snapshot to pay, as a frame of a large image has (a third or more of
      // the test rays hit: four times the hits needed).
      const auto rays = test::make_test_rays(
          soup, time, 12 * PrecomputedStrategy::kSnapshotHitsPerTriangle * soup.triangle_count(),
          3);
      const test::Answers want = test::answers_of(reference, rays);
      std::string first;
      // The first frame at this time: blending as it goes, or (after a busy frame at another
      // time) through a snapshot already.
      precomputed->prepare(time);
      EXPECT_EQ(precomputed->traces_snapshot(), time != 0.0f) << name << " at T=" << time;
      EXPECT_EQ(test::count_differences_from(*precomputed, want, rays, first), 0u)
          << name << " at T=" << time << ": " << first;
      precomputed->prepare(time);  // the next frame, after one that traced them all
      EXPECT_TRUE(precomputed->traces_snapshot()) << name << " at T=" << time;
      EXPECT_EQ(test::count_differences_from(*precomputed, want, rays, first), 0u)
          << name << " at T=" << time << ", through the snapshot: " << first;
    }
    // A frame of few rays does not pay for the next frame's snapshot.
    const auto few = test::make_test_rays(soup, 1.0f, 16, 5);
    std::vector<Hit> hits(few.size());
    precomputed->prepare(1.0f);
    precomputed->intersect_batch(few, hits);
    precomputed->prepare(1.0f);
    EXPECT_FALSE(precomputed->traces_snapshot()) << name;
  }
}

TEST(BihStrategies, PrecomputedAtLocalTimeEqualsEagerOnTheBlendedMesh) {
  const Animation sphere = test::make_sphere(30, 40, 1.0f, 4);
  const Animation soup = test::make_triangle_soup(3000, 4, 0.25f, 8);
  for (const Animation* animation : {&sphere, &soup}) {
    PrecomputedStrategy precomputed(*animation, {});
    EagerStrategy eager(*animation, {});
    for (float time : {0.1f, 1.5f, 2.9f}) {
      eager.prepare(time);
      precomputed.prepare(0.0f);  // the rays carry their own time instead
      auto rays = test::make_test_rays(*animation, time, 3000, 5);
      for (Ray& ray : rays) ray.time = time;
      const auto expected = test::reference_hits(*animation, time, rays);
      const auto a = test::compare_hits(*animation, time, precomputed, rays, expected);
      const auto b = test::compare_hits(*animation, time, eager, rays, expected);
      EXPECT_TRUE(a.perfect()) << a.first_failure;
      EXPECT_TRUE(b.perfect()) << b.first_failure;
      // Same vertices bit for bit, so the same distances exactly.
      for (const Ray& ray : rays) ASSERT_EQ(precomputed.intersect(ray).t, eager.intersect(ray).t);
    }
  }
}

}  // namespace
}  // namespace bihrt
