// Tests of the bihrt commands that trace (trace, stats, render) and of the top-level command
// line, run through the real executable as a user would. Answers are held against brute force
// computed here, image files against what a PNG reader finds in them.
#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bihrt/auto_strategy.hpp"
#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/io/ray_file.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/strategies.hpp"
#include "bihrt/watertight.hpp"
#include "cli_runner.hpp"
#include "strategy_checks.hpp"
#include "temp_dir.hpp"
#if BIHRT_WITH_EMBREE
#include "bihrt/embree/embree_strategies.hpp"
#endif

namespace bihrt {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::expect_user_error;
using test::files_in;
using test::run_cli;
using test::TempDir;

const Animation& doll() {
  static const Animation animation = [] {
    auto made = make_builtin_animation("doll");
    EXPECT_TRUE(made) << made.error().message;
    return std::move(made).value();
  }();
  return animation;
}

void write_bytes(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

std::vector<char> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// ---- trace -------------------------------------------------------------------------------

/// Rays from a sphere around the doll at `time`: two in three aimed at a random point of a
/// random triangle (hits, some of them of a nearer triangle), the others at a random point of
/// the bounds (mostly near misses); some turned away, some cut short by tmin or tmax; directions
/// not normalised.
std::vector<Ray> rays_at_doll(float time, std::size_t count) {
  std::vector<Vec3> positions(doll().vertex_count());
  doll().blend_positions(time, positions);
  const BBox bounds = doll().union_bounds();
  std::mt19937 random(20240601u);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::uniform_int_distribution<std::size_t> any_face(0, doll().triangle_count() - 1);
  const Vec3 centre = bounds.center(), extent = bounds.max - bounds.min;
  const float radius = length(extent);
  std::vector<Ray> rays(count);
  for (std::size_t i = 0; i < count; ++i) {
    Vec3 target = bounds.min +
                  Vec3{unit(random) * extent.x, unit(random) * extent.y, unit(random) * extent.z};
    if (i % 3 != 0) {
      const Face& f = doll().faces()[any_face(random)];
      float u = unit(random), v = unit(random);
      if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
      target = positions[f[0]] + (positions[f[1]] - positions[f[0]]) * u +
               (positions[f[2]] - positions[f[0]]) * v;
    }
    const Vec3 on_sphere =
        normalize(Vec3{unit(random) - 0.5f, unit(random) - 0.5f, unit(random) - 0.5f});
    Ray& ray = rays[i];
    ray.origin = centre + on_sphere * radius;
    ray.direction = (target - ray.origin) * (0.5f + 2.0f * unit(random));
    if (i % 10 == 0) ray.direction = ray.direction * -1.0f;  // away from the doll
    if (i % 7 == 0) ray.tmax = 0.5f * unit(random) + 0.2f;   // may end before the surface
    if (i % 11 == 0) ray.tmin = 0.3f * unit(random);
  }
  return rays;
}

bool same_t(float a, float b) {
  return std::fabs(a - b) <= 1e-5f * std::max(std::fabs(a), 1.0f);
}

struct HitComparison {
  std::size_t hits = 0;               ///< rays the reference hits
  std::size_t hit_miss_mismatch = 0;  ///< one hits, the other misses
  std::size_t t_mismatch = 0;         ///< both hit, t more than 1e-5 relative apart
  std::size_t prim_mismatch = 0;      ///< another triangle, and not hit alone at the same t
  /// The same triangle, but u, v name a point 1e-5 of the scene's size away from the
  /// reference's (barycentrics themselves are ill-conditioned on small triangles seen from
  /// afar), or a miss not written as t = inf, u = v = 0.
  std::size_t uv_mismatch = 0;
  /// The same triangle with t, u or v not bit for bit the reference's.
  std::size_t inexact = 0;
  std::string first;
};

std::string describe(const Hit& hit) {
  return "prim " + std::to_string(hit.prim) + " t " + std::to_string(hit.t) + " u " +
         std::to_string(hit.u) + " v " + std::to_string(hit.v);
}

/// The HITS a command wrote, against the reference's for the same rays on the mesh at `time`.
HitComparison compare_with_reference(const std::vector<Ray>& rays, const std::vector<Hit>& got,
                                     const std::vector<Hit>& want, float time) {
  std::vector<Vec3> positions(doll().vertex_count());
  doll().blend_positions(time, positions);
  HitComparison c;
  const auto note = [&](std::size_t& counter, std::size_t i) {
    if (counter++ == 0 && c.first.empty())
      c.first =
          "ray " + std::to_string(i) + ": " + describe(got[i]) + " instead of " + describe(want[i]);
  };
  for (std::size_t i = 0; i < rays.size(); ++i) {
    c.hits += want[i].found();
    if (got[i].found() != want[i].found()) {
      note(c.hit_miss_mismatch, i);
    } else if (!want[i].found()) {
      // A miss is written as t = +inf, u = v = 0.
      if (!(got[i].t == kInfinity && got[i].u == 0.0f && got[i].v == 0.0f)) note(c.uv_mismatch, i);
    } else if (!same_t(got[i].t, want[i].t)) {
      note(c.t_mismatch, i);
    } else if (got[i].prim == want[i].prim) {
      c.inexact += !(got[i].t == want[i].t && got[i].u == want[i].u && got[i].v == want[i].v);
      const Face& f = doll().faces()[got[i].prim];
      const auto point = [&](const Hit& h) {
        return positions[f[0]] + (positions[f[1]] - positions[f[0]]) * h.u +
               (positions[f[2]] - positions[f[0]]) * h.v;
      };
      if (length(point(got[i]) - point(want[i])) > 1e-5f * doll().union_bounds().diagonal())
        note(c.uv_mismatch, i);
    } else {
      const Face& f = doll().faces()[got[i].prim];
      TriangleHit alone;
      const bool tie =
          intersect_triangle(make_watertight_ray(rays[i]), positions[f[0]], positions[f[1]],
                             positions[f[2]], rays[i].tmin, rays[i].tmax, alone) &&
          same_t(alone.t, want[i].t);
      if (!tie) note(c.prim_mismatch, i);
    }
  }
  return c;
}

std::vector<std::string> traced_strategy_names() {
  std::vector<std::string> names;
  for (std::string_view n : strategy_names()) names.emplace_back(n);
#if BIHRT_WITH_EMBREE
  for (std::string_view n : embree_strategy_names()) names.emplace_back(n);
#endif
  return names;
}

TEST(CliTrace, HitsFileOfEveryStrategyMatchesBruteForce) {
  const TempDir dir;
  // Between keyframes 11 and 12, and the same number in binary as in the decimal argument.
  const float time = 11.375f;
  ASSERT_LT(time, doll().duration());
  const std::vector<Ray> rays = rays_at_doll(time, 3001);
  const fs::path rays_path = dir.path() / "rays.bin";
  write_bytes(rays_path, encode_rays(rays));
  const std::vector<Hit> want = test::reference_hits(doll(), time, rays);
  for (const std::string& name : traced_strategy_names()) {
    SCOPED_TRACE(name);
    const fs::path hits_path = dir.path() / (name + ".hits");
    const CliRun run =
        run_cli(dir, {"trace", "builtin:doll", "--strategy", name, "--time", "11.375", "--rays",
                      rays_path.string(), "--hits", hits_path.string()});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::vector<char> bytes = read_bytes(hits_path);
    ASSERT_EQ(bytes.size(), rays.size() * kHitRecordBytes);
    const HitComparison c = compare_with_reference(rays, decode_hits(bytes), want, time);
    // Most rays aimed at the doll hit it, and not all: both branches are exercised.
    EXPECT_GT(c.hits, rays.size() / 3);
    EXPECT_LT(c.hits, rays.size() * 9 / 10);
    const std::size_t disagreements =
        c.hit_miss_mismatch + c.t_mismatch + c.prim_mismatch + c.uv_mismatch;
    if (name.starts_with("embree-")) {
      // Embree's triangle test is not watertight and rounds otherwise: a ray grazing an edge of
      // the silhouette may slip past it, and one grazing a triangle's plane lands a little
      // further along it. Random rays graze rarely.
      EXPECT_LE(disagreements, rays.size() / 500) << c.first;
    } else {
      // The same watertight test on the same blended vertices (triangle_leaf.hpp): the same
      // answer, bit for bit, unless another triangle lies at the same distance.
      EXPECT_EQ(disagreements, 0u) << c.first;
      EXPECT_EQ(c.inexact, 0u) << c.first;
    }
    // The summary line goes to stderr, and counts the hits that were written.
    EXPECT_NE(run.err.find(std::to_string(rays.size()) + " rays"), std::string::npos) << run.err;
  }
}

TEST(CliTrace, QuietPrintsNothing) {
  const TempDir dir;
  const fs::path rays_path = dir.path() / "rays.bin";
  write_bytes(rays_path, encode_rays(rays_at_doll(0.0f, 10)));
  const CliRun run = run_cli(dir, {"trace", "builtin:doll", "--rays", rays_path.string(), "--hits",
                                   (dir.path() / "hits.bin").string(), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(read_bytes(dir.path() / "hits.bin").size(), 10 * kHitRecordBytes);
}

TEST(CliTrace, ARaysFileOfABadSizeIsAnErrorAndWritesNoHits) {
  const TempDir dir;
  std::vector<char> bytes = encode_rays(rays_at_doll(0.0f, 4));
  bytes.resize(bytes.size() + 5);
  const fs::path rays_path = dir.path() / "odd.bin";
  write_bytes(rays_path, bytes);
  const fs::path hits_path = dir.path() / "hits.bin";
  expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--rays", rays_path.string(), "--hits",
                                  hits_path.string()}),
                    rays_path.string());
  EXPECT_FALSE(fs::exists(hits_path));
  EXPECT_EQ(files_in(dir.path()),
            (std::vector<std::string>{"odd.bin", "stderr.txt", "stdout.txt"}));

  const fs::path missing = dir.path() / "missing.bin";
  expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--rays", missing.string(), "--hits",
                                  hits_path.string()}),
                    missing.string());
  EXPECT_FALSE(fs::exists(hits_path));

  // A directory where the rays file should be: a user error naming it, not a crash.
  const fs::path folder = dir.path() / "a_folder";
  fs::create_directory(folder);
  expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--rays", folder.string(), "--hits",
                                  hits_path.string()}),
                    folder.string() + ": cannot read file: Is a directory");
  EXPECT_FALSE(fs::exists(hits_path));
}

TEST(CliTrace, ATimeOutsideTheAnimationIsAnError) {
  const TempDir dir;
  const fs::path rays_path = dir.path() / "rays.bin";
  write_bytes(rays_path, encode_rays(rays_at_doll(0.0f, 4)));
  const fs::path hits_path = dir.path() / "hits.bin";
  const std::string last = std::to_string(doll().duration());
  const std::vector<std::string> outside = {"-0.5", std::to_string(doll().duration() + 0.25f),
                                            "nan", "inf", "soon"};
  for (const std::string& time : outside) {
    SCOPED_TRACE(time);
    expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--time", time, "--rays",
                                    rays_path.string(), "--hits", hits_path.string()}),
                      "time");
    EXPECT_FALSE(fs::exists(hits_path));
  }
  // Both ends are inside.
  for (const std::string& time : {std::string("0"), last}) {
    const CliRun run = run_cli(dir, {"trace", "builtin:doll", "--time", time, "--rays",
                                     rays_path.string(), "--hits", hits_path.string()});
    EXPECT_EQ(run.exit_code, 0) << time << ": " << run.err;
  }
}

TEST(CliTrace, HitsThatCannotBeWrittenAreAnErrorAndLeaveNoFile) {
  const TempDir dir;
  const fs::path rays_path = dir.path() / "rays.bin";
  write_bytes(rays_path, encode_rays(rays_at_doll(0.0f, 8)));
  // A directory where the file should go, and a file in a directory that does not exist.
  fs::create_directory(dir.path() / "taken");
  for (const fs::path& hits : {dir.path() / "taken", dir.path() / "no" / "hits.bin"}) {
    SCOPED_TRACE(hits.string());
    expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--rays", rays_path.string(), "--hits",
                                    hits.string()}),
                      hits.string());
    // Nothing beside what was there: no temporary file, no half-written hits.
    EXPECT_EQ(files_in(dir.path()),
              (std::vector<std::string>{"rays.bin", "stderr.txt", "stdout.txt", "taken"}));
    EXPECT_TRUE(fs::is_empty(dir.path() / "taken"));
  }
}

// ---- stats -------------------------------------------------------------------------------

nlohmann::json stats_json(const TempDir& dir, const std::string& animation,
                          const std::string& strategy, const std::string& time = "0",
                          const std::string& max_cuts = "3") {
  const CliRun run = run_cli(dir, {"stats", animation, "--strategy", strategy, "--time", time,
                                   "--max-cuts", max_cuts, "--repeats", "1", "--json"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(nlohmann::json::accept(run.out)) << run.out;
  return nlohmann::json::parse(run.out, nullptr, false);
}

/// A tree's shape and SAH cost, walked here from its nodes (tree_stats.hpp's definition: an
/// inner node costs 1, a leaf its triangle count, each weighted by the half area of its region,
/// the parent's region cut at the node's clip plane, over the root's).
struct WalkedTree {
  std::size_t nodes = 0, leaves = 0, max_depth = 0, triangles = 0;
  double weighted_cost = 0.0;
};

template <class Tree>
void walk(const Tree& tree, std::uint32_t index, const BBox& region, std::size_t depth,
          WalkedTree& out) {
  const BihNode& node = tree.node(index);
  const Vec3 e = region.max - region.min;
  const double half_area = double(e.x) * e.y + double(e.y) * e.z + double(e.z) * e.x;
  ++out.nodes;
  out.max_depth = std::max(out.max_depth, depth);
  // An empty-space cut's empty side: a node, but no leaf, and nothing a ray pays for.
  if (node.is_leaf() && node.prim_count() == 0) return;
  if (node.is_leaf()) {
    ++out.leaves;
    out.triangles += node.prim_count();
    out.weighted_cost += half_area * node.prim_count();
    return;
  }
  out.weighted_cost += half_area;
  BBox left = region, right = region;
  left.max[node.axis()] = std::min(region.max[node.axis()], node.clip_left());
  right.min[node.axis()] = std::max(region.min[node.axis()], node.clip_right());
  walk(tree, node.left_child(), left, depth + 1, out);
  walk(tree, node.right_child(), right, depth + 1, out);
}

/// The tree that `name`, made here with `config` and prepared for `time`, traces, walked.
WalkedTree walk_tree_of(const std::string& name, float time, const BihConfig& config) {
  auto made = make_strategy(name, doll(), config);
  EXPECT_TRUE(made) << made.error().message;
  (*made)->prepare(time);
  const Strategy& serving = serving_strategy(**made);
  WalkedTree walked;
  BBox bounds, cost_bounds;  // the root box, and the box whose rays the cost is given for
  if (const auto* eager = dynamic_cast<const EagerStrategy*>(&serving)) {
    bounds = eager->tree().bounds;
    walk(eager->tree(), 0, bounds, 0, walked);
  } else if (const auto* lazy = dynamic_cast<const LazyStrategy*>(&serving)) {
    lazy->tree().build_all();
    bounds = lazy->tree().bounds();
    walk(lazy->tree(), 0, bounds, 0, walked);
  } else if (const auto* precomputed = dynamic_cast<const PrecomputedStrategy*>(&serving)) {
    // The pair's tree with its planes blended to the frame's time, as traversal sees it.
    const KeyframeTime at = precomputed->locate(time);
    bounds = precomputed->tree_at(at).bounds;
    walk(precomputed->nodes_at(at), 0, bounds, 0, walked);
    // A sub-interval's tree is costed per ray hitting the box of all of its pair's trees.
    cost_bounds = precomputed->pair_bounds(at.pair);
  } else {
    ADD_FAILURE() << name << " serves no BIH";
  }
  if (cost_bounds.is_empty()) cost_bounds = bounds;
  const Vec3 e = cost_bounds.max - cost_bounds.min;
  walked.weighted_cost /= double(e.x) * e.y + double(e.y) * e.z + double(e.z) * e.x;
  return walked;
}

/// The CLI's description of a tree against the tree built here with the same settings.
void expect_describes(const nlohmann::json& s, const WalkedTree& want) {
  EXPECT_EQ(s.at("nodes").get<std::size_t>(), want.nodes);
  EXPECT_EQ(s.at("leaves").get<std::size_t>(), want.leaves);
  EXPECT_EQ(s.at("max_depth").get<std::size_t>(), want.max_depth);
  // tree_stats.hpp takes each half area as a float (BBox::half_area: three products, two
  // sums, so within 4 * 2^-24 of the exact value) where this walk takes it in double; every
  // term is positive, so the sums agree to the same relative bound.
  EXPECT_NEAR(s.at("sah_cost").get<double>(), want.weighted_cost,
              4.0 * 0x1p-24 * want.weighted_cost);
}

TEST(CliStats, JsonDescribesATreeOfEveryBihStrategy) {
  const TempDir dir;
  std::map<std::string, nlohmann::json> stats;
  for (const std::string& name : std::vector<std::string>(std::begin(test::kTreeStrategies),
                                                          std::end(test::kTreeStrategies))) {
    SCOPED_TRACE(name);
    const nlohmann::json s = stats_json(dir, "builtin:doll", name, "2.5");
    ASSERT_TRUE(s.is_object());
    for (const char* key :
         {"nodes", "leaves", "max_depth", "sah_cost", "memory_bytes", "prepare_ms"})
      ASSERT_TRUE(s.contains(key)) << key;
    // The tree the CLI describes is the one the default settings build, walked here; for
    // auto, the tree of the strategy serving its one frame, which serves it here too.
    const WalkedTree want = walk_tree_of(name, 2.5f, {});
    expect_describes(s, want);
    EXPECT_EQ(want.triangles, doll().triangle_count());
    const auto leaves = s.at("leaves").get<std::size_t>();
    EXPECT_GT(s.at("memory_bytes").get<std::size_t>(), want.nodes * 8);
    // A rebuilding strategy's prepare builds a tree of thousands of triangles: measurably long.
    if (name == "eager" || name == "lazy" || name == "refit") {
      EXPECT_GT(s.at("prepare_ms").get<double>(), 0.0);
    }
    // Every built tree gets empty-space cuts on the doll.
    EXPECT_GT(s.at("cuts").get<std::size_t>(), 0u);
    std::size_t histogram_leaves = 0;
    for (const auto& count : s.at("leaf_size_histogram"))
      histogram_leaves += count.get<std::size_t>();
    EXPECT_EQ(histogram_leaves, leaves);
    EXPECT_EQ(s.at("strategy").get<std::string>(), name);
    EXPECT_EQ(s.at("triangles").get<std::size_t>(), doll().triangle_count());
    stats[name] = s;
  }
  // The lazy tree, once fully expanded, is the eager tree, cuts included, and without cuts
  // (--max-cuts 0) the eager tree without them, which costs more.
  for (const char* key : {"nodes", "cuts", "max_depth"})
    EXPECT_EQ(stats["eager"].at(key), stats["lazy"].at(key)) << key;
  EXPECT_DOUBLE_EQ(stats["eager"].at("sah_cost").get<double>(),
                   stats["lazy"].at("sah_cost").get<double>());
  const nlohmann::json uncut = stats_json(dir, "builtin:doll", "eager", "2.5", "0");
  const nlohmann::json lazy_uncut = stats_json(dir, "builtin:doll", "lazy", "2.5", "0");
  EXPECT_EQ(uncut.at("cuts"), 0);
  EXPECT_EQ(uncut.at("nodes"), lazy_uncut.at("nodes"));
  EXPECT_EQ(uncut.at("max_depth"), lazy_uncut.at("max_depth"));
  EXPECT_DOUBLE_EQ(uncut.at("sah_cost").get<double>(), lazy_uncut.at("sah_cost").get<double>());
  EXPECT_LT(stats["lazy"].at("sah_cost").get<double>(),
            0.8 * lazy_uncut.at("sah_cost").get<double>());
  // Each keyframe-pair tree is built once: only they report setup time.
  EXPECT_GT(stats["precomputed"].at("setup_ms").get<double>(), 0.0);
  EXPECT_EQ(stats["eager"].at("setup_ms").get<double>(), 0.0);
}

TEST(CliStats, LeafSizeAndMaxDepthChangeTheTree) {
  const TempDir dir;
  for (const std::string name : {"eager", "lazy", "precomputed-sah"}) {
    SCOPED_TRACE(name);
    // The SAH-built trees have a leaf size of their own.
    const std::string leaf_flag = name == "precomputed-sah" ? "--sah-leaf-size" : "--leaf-size";
    const auto run_stats = [&](const std::string& leaf_size, const std::string& max_depth,
                               const std::string& max_cuts = "3") {
      const CliRun run = run_cli(
          dir, {"stats", "builtin:doll", "--strategy", name, "--time", "1.5", "--repeats", "1",
                "--json", leaf_flag, leaf_size, "--max-depth", max_depth, "--max-cuts", max_cuts});
      EXPECT_EQ(run.exit_code, 0) << run.err;
      return nlohmann::json::parse(run.out);
    };
    BihConfig small_leaves;
    small_leaves.max_leaf_size = small_leaves.sah_max_leaf_size = 2;
    const nlohmann::json small = run_stats("2", "60");
    expect_describes(small, walk_tree_of(name, 1.5f, small_leaves));
    // --max-depth bounds the splits; empty-space cuts add levels above them, so the bound is
    // checked on the tree without cuts.
    BihConfig shallow;
    shallow.max_leaf_size = shallow.sah_max_leaf_size = 2;
    shallow.max_depth = 7;
    shallow.cuts.max_cuts_per_node = 0;
    const nlohmann::json low = run_stats("2", "7", "0");
    expect_describes(low, walk_tree_of(name, 1.5f, shallow));
    EXPECT_LE(low.at("max_depth").get<std::size_t>(), 7u);
    EXPECT_LT(low.at("nodes").get<std::size_t>(), small.at("nodes").get<std::size_t>());
    // Smaller leaves than the defaults (4, and 8 for the SAH): more of them.
    EXPECT_GT(small.at("leaves").get<std::size_t>(),
              stats_json(dir, "builtin:doll", name, "1.5").at("leaves").get<std::size_t>());
  }
}

TEST(CliStats, SahSplitsGiveKeyframePairTreesNoHigherCost) {
  const TempDir dir;
  for (const std::string animation : {"builtin:doll", "builtin:hand"}) {
    SCOPED_TRACE(animation);
    // The splits compared as built: empty-space cuts bring both to about the same cost.
    const double global = stats_json(dir, animation, "precomputed", "1.5", "0").at("sah_cost");
    const double sah = stats_json(dir, animation, "precomputed-sah", "1.5", "0").at("sah_cost");
    EXPECT_LE(sah, global);
    const double cut = stats_json(dir, animation, "precomputed", "1.5").at("sah_cost");
    EXPECT_LT(cut, 0.8 * global);
  }
}

TEST(CliStats, PairTreeOptionsReachTheTrees) {
  const TempDir dir;
  const auto run_stats = [&](std::vector<std::string> options) {
    std::vector<std::string> args = {"stats",  "builtin:doll", "--strategy", "precomputed-sah",
                                     "--time", "1.5",          "--repeats",  "1",
                                     "--json"};
    args.insert(args.end(), options.begin(), options.end());
    const CliRun run = run_cli(dir, args);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return nlohmann::json::parse(run.out);
  };
  BihConfig temporal;
  temporal.temporal_sah_samples = 3;
  const nlohmann::json with = run_stats({"--temporal-sah", "3"});
  expect_describes(with, walk_tree_of("precomputed-sah", 1.5f, temporal));
  const nlohmann::json without = run_stats({});
  EXPECT_NE(with.at("sah_cost"), without.at("sah_cost"));
  EXPECT_EQ(without.at("pair_trees"), 1);
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--temporal-sah", "9"}),
                    "--temporal-sah");
  // Four trees over the pair, each over a quarter of it: the one of T, costed per ray that
  // hits the pair's box, is cheaper than the one tree over the whole pair.
  BihConfig quarters;
  quarters.sub_intervals = 4;
  const nlohmann::json four = run_stats({"--sub-intervals", "4"});
  expect_describes(four, walk_tree_of("precomputed-sah", 1.5f, quarters));
  EXPECT_EQ(four.at("pair_trees"), 4);
  EXPECT_LT(four.at("sah_cost").get<double>(), without.at("sah_cost").get<double>());
  EXPECT_GT(four.at("memory_bytes").get<double>(), 3.0 * without.at("memory_bytes").get<double>());
  EXPECT_GE(run_stats({"--sub-intervals", "auto"}).at("pair_trees").get<int>(), 1);
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--sub-intervals", "3"}),
                    "--sub-intervals");
}

TEST(CliStats, AStrategyWithoutABihIsAnError) {
  const TempDir dir;
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--strategy", "brute-force"}),
                    "brute-force");
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--time", "-1"}), "time");
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--time", "nan"}), "time");
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--still-parts", "apart"}),
                    "--still-parts apart");
}

TEST(CliStats, AMostlyStillMeshIsDescribedAsOneTree) {
  // Two keyframes of three triangles, two of which never move: by default bench and render set
  // them apart, and stats still describes the one tree over all three.
  const TempDir dir;
  const std::string still = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 2 1 0\n";
  dir.write("frame_0.obj", still + "v 0 0 1\nv 1 0 1\nv 0 1 1\nf 1 2 3\nf 4 5 6\nf 7 8 9\n");
  dir.write("frame_1.obj", still + "v 0 0 2\nv 1 0 2\nv 0 1 2\nf 1 2 3\nf 4 5 6\nf 7 8 9\n");
  const auto run = run_cli(dir, {"stats", dir.path().string(), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json stats = nlohmann::json::parse(run.out);
  EXPECT_EQ(stats.at("triangles").get<std::size_t>(), 3u) << run.out;
  // The tree's leaves hold all three, the still ones too.
  EXPECT_NEAR(stats.at("leaves").get<double>() * stats.at("mean_leaf_size").get<double>(), 3.0,
              1e-9)
      << run.out;
}

// ---- render ------------------------------------------------------------------------------

struct PngInfo {
  bool ok = false;
  int width = 0, height = 0, channels = 0;
};

PngInfo png_info(const fs::path& path) {
  PngInfo info;
  info.ok = stbi_info(path.c_str(), &info.width, &info.height, &info.channels) == 1;
  return info;
}

TEST(CliRender, WritesAPngOfTheRequestedSize) {
  const TempDir dir;
  const fs::path out = dir.path() / "x.png";
  const CliRun run = run_cli(dir, {"render", "builtin:doll", "--size", "64x48", "--out",
                                   out.string(), "--time", "1.5", "--shadows", "--ao", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const PngInfo info = png_info(out);
  ASSERT_TRUE(info.ok);
  EXPECT_EQ(info.width, 64);
  EXPECT_EQ(info.height, 48);
  EXPECT_EQ(info.channels, 3);
  EXPECT_NE(run.out.find(out.string()), std::string::npos) << run.out;
  // No temporary file is left beside it.
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"stderr.txt", "stdout.txt", "x.png"}));
}

TEST(CliRender, FramesFollowThePatternIntoDirectoriesItCreates) {
  const TempDir dir;
  const fs::path frames = dir.path() / "a" / "b";
  const CliRun run =
      run_cli(dir, {"render", "builtin:doll", "--size", "24x16", "--frames", "3", "--strategy",
                    "lazy", "--out", (frames / "f_%02d.png").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_EQ(files_in(frames), (std::vector<std::string>{"f_00.png", "f_01.png", "f_02.png"}));
  for (const std::string name : {"f_00.png", "f_01.png", "f_02.png"}) {
    const PngInfo info = png_info(frames / name);
    EXPECT_TRUE(info.ok) << name;
    EXPECT_EQ(info.width, 24);
    EXPECT_EQ(info.height, 16);
  }
}

/// The standard output of a shell command line, and its exit code.
std::pair<std::string, int> shell_output(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {"", -1};
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int status = ::pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

TEST(CliRender, VideoHasEveryFrameAtTheSizeAndRateAsked) {
  // The real encoder, not a stand-in: the set-up installs Debian's ffmpeg, whose ffprobe then
  // counts the frames the video really holds.
  const auto [ffprobe_path, which] = shell_output("command -v ffprobe");
  ASSERT_EQ(which, 0) << "ffprobe is not on PATH: install ffmpeg (scripts/setup.sh does)";
  const TempDir dir;
  const fs::path video = dir.path() / "clip" / "doll.mp4";
  const CliRun run =
      run_cli(dir, {"render", "builtin:doll", "--size", "48x32", "--frames", "7", "--fps", "12",
                    "--out", (dir.path() / "f_%02d.png").string(), "--video", video.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find(video.string() + ": 7 frames at 12 fps"), std::string::npos) << run.out;
  std::string command =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=width,height,nb_read_frames,r_frame_rate -of "
      "default=noprint_wrappers=1 ";
  test::append_quoted(command, video.string());
  const auto [probe, probe_code] = shell_output(command);
  ASSERT_EQ(probe_code, 0) << probe;
  std::map<std::string, std::string> stream;
  std::istringstream lines(probe);
  for (std::string line; std::getline(lines, line);)
    if (const std::size_t eq = line.find('='); eq != std::string::npos)
      stream[line.substr(0, eq)] = line.substr(eq + 1);
  EXPECT_EQ(stream["width"], "48") << probe;
  EXPECT_EQ(stream["height"], "32") << probe;
  EXPECT_EQ(stream["nb_read_frames"], "7") << probe;
  EXPECT_EQ(stream["r_frame_rate"], "12/1") << probe;
  // ffmpeg wrote to a temporary file renamed into place: nothing else is left beside it.
  EXPECT_EQ(files_in(video.parent_path()), (std::vector<std::string>{"doll.mp4"}));
}

TEST(CliRender, AFrameThatCannotBeWrittenStopsWithAnErrorAndLeavesNoPartialFile) {
  const TempDir dir;
  const fs::path frames = dir.path() / "frames";
  fs::create_directories(frames / "f_02.png");  // frame 2 cannot be written where it belongs
  const CliRun run = run_cli(dir, {"render", "builtin:doll", "--size", "16x16", "--frames", "4",
                                   "--out", (frames / "f_%02d.png").string()});
  expect_user_error(run, "f_02.png");
  // The frames before it are whole images; frame 2 left no temporary file, frame 3 none at all.
  EXPECT_EQ(files_in(frames), (std::vector<std::string>{"f_00.png", "f_01.png", "f_02.png"}));
  EXPECT_TRUE(png_info(frames / "f_00.png").ok);
  EXPECT_TRUE(png_info(frames / "f_01.png").ok);
  EXPECT_TRUE(fs::is_empty(frames / "f_02.png"));
}

/// The pixels of a PNG file, row by row.
std::vector<Rgb8> png_pixels(const fs::path& path) {
  int width = 0, height = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &width, &height, &channels, 3);
  if (data == nullptr) {
    ADD_FAILURE() << "cannot read " << path;
    return {};
  }
  std::vector<Rgb8> pixels(std::size_t(width) * std::size_t(height));
  for (std::size_t i = 0; i < pixels.size(); ++i)
    pixels[i] = {data[3 * i], data[3 * i + 1], data[3 * i + 2]};
  stbi_image_free(data);
  return pixels;
}

std::string vec3_arg(const Vec3& v) {
  return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z);
}

TEST(CliRender, EyeLookAtAndUpPlaceTheCamera) {
  const TempDir dir;
  // A camera placed by hand, off to the side and below, in coordinates that print exactly.
  const BBox box = doll().union_bounds();
  const Vec3 look_at{std::round(box.center().x), std::round(box.center().y),
                     std::round(box.center().z)};
  const float away = std::ceil(box.diagonal());
  RenderOptions options;
  options.width = 40;
  options.height = 30;
  auto eager = make_strategy("eager", doll());
  ASSERT_TRUE(eager);
  (*eager)->prepare(0.0f);
  std::vector<std::vector<Rgb8>> images;
  for (const Vec3& up : {Vec3{0, 1, 0}, Vec3{1, 0, 0}}) {
    CameraSpec spec;
    spec.eye = look_at + Vec3{away, -0.5f * away, 0.25f * away};
    spec.look_at = look_at;
    spec.up = up;
    SCOPED_TRACE("up " + vec3_arg(up));
    const fs::path out = dir.path() / "camera.png";
    const CliRun run = run_cli(
        dir, {"render", "builtin:doll", "--size", "40x30", "--eye", vec3_arg(spec.eye), "--look-at",
              vec3_arg(spec.look_at), "--up", vec3_arg(up), "--out", out.string()});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    // The same image as a renderer given that camera here.
    auto renderer = Renderer::create(doll(), spec, options);
    ASSERT_TRUE(renderer) << renderer.error().message;
    const FrameStats stats = renderer->render(**eager, 0.0f);
    EXPECT_GT(stats.primary_hits, 40u * 30u / 50u);  // the doll is in view
    const std::vector<Rgb8> got = png_pixels(out);
    ASSERT_EQ(got.size(), renderer->image().pixels().size());
    EXPECT_TRUE(std::equal(got.begin(), got.end(), renderer->image().pixels().begin(),
                           [](Rgb8 a, Rgb8 b) { return a.r == b.r && a.g == b.g && a.b == b.b; }));
    images.push_back(got);
  }
  // Another up vector turns the image: the option is not ignored.
  EXPECT_FALSE(std::equal(images[0].begin(), images[0].end(), images[1].begin(),
                          [](Rgb8 a, Rgb8 b) { return a.r == b.r && a.g == b.g && a.b == b.b; }));
}

TEST(CliRender, EveryStrategyRenders) {
  const TempDir dir;
  for (std::string_view name : strategy_names()) {
    const fs::path out = dir.path() / (std::string(name) + ".png");
    const CliRun run = run_cli(dir, {"render", "builtin:doll", "--size", "16x16", "--strategy",
                                     std::string(name), "--out", out.string()});
    EXPECT_EQ(run.exit_code, 0) << name << ": " << run.err;
    EXPECT_TRUE(png_info(out).ok) << name;
  }
}

TEST(CliRender, BadSettingsAreOneErrorLineAndWriteNothing) {
  const TempDir dir;
  const fs::path out = dir.path() / "x.png";
  const std::vector<std::string> render = {"render", "builtin:doll", "--out", out.string()};
  const auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = render;
    args.insert(args.end(), extra.begin(), extra.end());
    return run_cli(dir, args);
  };
  for (const std::string size :
       {"10", "0x10", "10x", "x10", "10x10x10", "axb", "9000x10", "-4x4"}) {
    SCOPED_TRACE(size);
    expect_user_error(with({"--size", size}), "--size");
  }
  expect_user_error(with({"--size", "8x8", "--strategy", "fastest"}), "fastest");
  expect_user_error(with({"--size", "8x8", "--time", "-1"}), "--time");
  expect_user_error(with({"--size", "8x8", "--time", "99"}), "--time");
  expect_user_error(with({"--size", "8x8", "--time", "nan"}), "--time");
  expect_user_error(with({"--size", "8x8", "--time", "1", "--frames", "2"}), "--frames");
  expect_user_error(with({"--size", "8x8", "--frames", "0"}), "--frames");
  expect_user_error(with({"--size", "8x8", "--frames", "2"}), "--out");  // x.png: no %d
  expect_user_error(with({"--size", "8x8", "--fov", "180"}), "--fov");
  expect_user_error(with({"--size", "8x8", "--ao", "-2"}), "--ao");
  expect_user_error(with({"--size", "8x8", "--eye", "1,2"}), "--eye");
  expect_user_error(with({"--size", "8x8", "--eye", "0,0,0", "--look-at", "0,0,0"}), "");
  expect_user_error(with({"--size", "8x8", "--video", "x.mp4"}), "--video");
  expect_user_error(with({"--size", "8x8", "--shutter", "-0.5"}), "--shutter");
  expect_user_error(with({"--size", "8x8", "--shutter", "nan"}), "--shutter");
  expect_user_error(with({"--size", "8x8", "--spp", "0"}), "--spp");
  expect_user_error(with({"--size", "8x8", "--spp", "2000"}), "--spp");
  // A strategy with one tree per frame cannot see rays at their own times.
  expect_user_error(with({"--size", "8x8", "--shutter", "0.5", "-s", "eager"}), "eager");
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"stderr.txt", "stdout.txt"}));
}

TEST(CliRender, AnOpenShutterBlursWithTheStrategiesThatTraceOwnTimes) {
  const TempDir dir;
  const auto render = [&](const std::string& strategy, const std::string& shutter) {
    const fs::path out = dir.path() / (strategy + "_" + shutter + ".png");
    const CliRun run =
        run_cli(dir, {"render", "builtin:hand", "--size", "40x40", "--time", "1.5", "--strategy",
                      strategy, "--shutter", shutter, "--spp", "4", "--out", out.string()});
    EXPECT_EQ(run.exit_code, 0) << strategy << ": " << run.err;
    return png_pixels(out);
  };
  const auto same = [](const std::vector<Rgb8>& a, const std::vector<Rgb8>& b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
  };
  const std::vector<Rgb8> blurred = render("precomputed", "0.5");
  EXPECT_TRUE(same(render("precomputed-sah", "0.5"), blurred));
  EXPECT_TRUE(same(render("brute-force", "0.5"), blurred));
  // A closed shutter is the unblurred frame, whatever the strategy.
  const std::vector<Rgb8> sharp = render("eager", "0");
  EXPECT_TRUE(same(render("precomputed", "0"), sharp));
  EXPECT_FALSE(same(blurred, sharp));
}

// ---- the command line as a whole ---------------------------------------------------------

TEST(CliCommands, EveryCommandsHelpNamesItsOptions) {
  const TempDir dir;
  const std::map<std::string, std::vector<std::string>> options = {
      {"info", {"--json"}},
      {"export", {"outdir"}},
      {"stats", {"--strategy", "--time", "--repeats", "--json", "--leaf-size", "--max-depth"}},
      {"trace",
       {"--strategy", "--time", "--rays", "--hits", "--quiet", "--leaf-size", "--max-depth"}},
      {"render",
       {"--strategy", "--size", "--time", "--frames", "--out", "--shadows", "--ao", "--eye",
        "--look-at", "--up", "--fov", "--video", "--fps", "--shutter", "--spp", "--threads"}},
      {"view",
       {"--strategy", "--size", "--window", "--time", "--speed", "--paused", "--shadows", "--ao",
        "--frames", "--screenshot", "--hide-overlay", "xvfb-run"}},
  };
  for (const auto& [command, names] : options) {
    SCOPED_TRACE(command);
    const CliRun run = run_cli(dir, {command, "--help"});
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err, "");
    for (const std::string& name : names)
      EXPECT_NE(run.out.find(name), std::string::npos) << name << " in\n" << run.out;
  }
  // Commands that trace name every strategy they accept.
  for (const std::string command : {"stats", "trace", "render", "view"}) {
    const CliRun run = run_cli(dir, {command, "--help"});
    for (std::string_view name : strategy_names())
      EXPECT_NE(run.out.find(name), std::string::npos) << command << ": " << name;
  }
}

TEST(CliCommands, TopLevelHelpListsEveryCommand) {
  const TempDir dir;
  const CliRun run = run_cli(dir, {"--help"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  for (const char* command : {"info", "export", "stats", "trace", "render", "bench", "view"})
    EXPECT_NE(run.out.find(command), std::string::npos) << command << " in\n" << run.out;
}

TEST(CliCommands, MistakesOnTheCommandLineAreOneErrorLine) {
  const TempDir dir;
  expect_user_error(run_cli(dir, {}), "a command is required");
  expect_user_error(run_cli(dir, {"frobnicate"}), "frobnicate");
  expect_user_error(run_cli(dir, {"info"}), "animation");
  expect_user_error(run_cli(dir, {"info", "builtin:doll", "--frobnicate"}), "--frobnicate");
  expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--strategy", "fastest", "--rays",
                                  "r.bin", "--hits", "h.bin"}),
                    "fastest");
  expect_user_error(run_cli(dir, {"trace", "builtin:doll", "--hits", "h.bin"}), "--rays");
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--leaf-size", "0"}), "--leaf-size");
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--repeats", "zero"}), "--repeats");
  expect_user_error(run_cli(dir, {"stats", "builtin:nothing"}), "nothing");
}

}  // namespace
}  // namespace bihrt
