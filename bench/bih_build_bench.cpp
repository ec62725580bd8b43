// Build speed of the BIH, the per-frame cost of the eager strategy, in million triangles per
// second, on each built-in animation: the full rebuild (blend + keys + sort + tree + leaf
// triangles + empty-space cuts), the same without the cuts, the cuts alone, the tree alone over
// given boxes, the lazy reset, the one-time precomputed trees with either heuristic, and, when
// Embree is built in, embree-rebuild's prepare (blend + Morton build) on the same mesh.
//
// Times are wall-clock (both builders use both cores). The host is noisy: compare medians of
// interleaved repetitions from one run, e.g.
//   bih_build_bench --benchmark_filter='prepare/.*/fairy' --benchmark_repetitions=9
//                   --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include "bench_check.hpp"
#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/brute_force.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/strategies.hpp"
#if BIHRT_WITH_EMBREE
#include "bihrt/embree/embree_strategies.hpp"
#endif

namespace bihrt {
namespace {

bool smoke() {
  return std::getenv("BIHRT_BENCH_SMOKE") != nullptr;
}

const Animation& animation(const std::string& name) {
  static std::map<std::string, Animation> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    auto made = make_builtin_animation(name);
    if (!made) std::abort();
    it = cache.emplace(name, std::move(made).value()).first;
  }
  return it->second;
}

/// Strategies whose per-frame prepare is measured.
constexpr std::string_view kPreparedStrategies[] = {"eager", "lazy", "refit",
#if BIHRT_WITH_EMBREE
                                                    "embree-rebuild"
#endif
};

void report_triangles(benchmark::State& state, std::size_t triangles) {
  state.counters["Mtris/s"] =
      benchmark::Counter(double(triangles) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["tris"] = double(triangles);
}

/// Whether the tree `strategy` last prepared, for `time`, gives the brute-force hits on a fan
/// of rays from the front of the mesh (what is timed is a tree, so check the tree). Empty when
/// it does; otherwise what differs. bihrt's trees run the reference's own triangle test, so
/// they must agree to the bit; Embree rounds otherwise, so its t may differ in the last digits
/// and, as `bihrt bench` allows, two rays that graze an edge may name the neighbour.
template <class Intersect>
std::string check_hits(const Animation& anim, float time, bool exact, Intersect&& intersect) {
  std::vector<Vec3> positions(anim.vertex_count());
  const BBox box = anim.blend_positions(time, positions);
  const Vec3 eye = box.center() + Vec3{0.0f, 0.0f, 2.0f * box.diagonal()};
  std::size_t hits = 0, differing = 0;
  std::string first;
  constexpr int kSide = 12;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const Vec3 target =
          box.min + box.extent() * Vec3{(float(x) + 0.5f) / kSide, (float(y) + 0.5f) / kSide, 0.5f};
      const Ray ray{eye, target - eye};
      const Hit want = intersect_brute_force(anim.faces(), positions, ray);
      const Hit got = intersect(ray);
      hits += want.found();
      const bool same =
          got.prim == want.prim &&
          (exact ? got.t == want.t
                 : std::abs(got.t - want.t) <= 1e-4f * std::abs(want.t) || !want.found());
      if (same) continue;
      if (differing++ == 0)
        first = "T=" + std::to_string(time) + ": ray to (" + std::to_string(x) + "," +
                std::to_string(y) + ") hits triangle " + std::to_string(got.prim) +
                " at t=" + std::to_string(got.t) + ", brute force " + std::to_string(want.prim) +
                " at t=" + std::to_string(want.t);
    }
  if (hits == 0) return "no ray hits the mesh: the check checks nothing";
  return differing > (exact ? 0u : 2u) ? std::to_string(differing) + " rays differ; " + first : "";
}

std::string check_hits(const Animation& anim, float time, const Strategy& strategy) {
  return check_hits(anim, time, !strategy.name().starts_with("embree-"),
                    [&](const Ray& ray) { return strategy.intersect(ray); });
}

/// A strategy's prepare(T) over the animation played as `bihrt bench` plays it, four frames
/// per keyframe interval, looping: what a frame costs before its first ray.
void prepare(benchmark::State& state, const std::string& name, Strategy& strategy) {
  constexpr float kFrameStep = 0.25f;
  const Animation& anim = animation(name);
  float time = 0.0f, prepared = 0.0f;
  for (auto _ : state) {
    strategy.prepare(time);
    benchmark::ClobberMemory();
    prepared = time;
    time = time + kFrameStep > anim.duration() ? 0.0f : time + kFrameStep;
  }
  if (const std::string wrong = check_hits(anim, prepared, strategy); !wrong.empty())
    return bench::fail_check(state, wrong);
  report_triangles(state, anim.triangle_count());
}

/// The prepare of a strategy by name: eager, lazy, refit, or embree-rebuild when built in.
void prepare_named(benchmark::State& state, const std::string& name, std::string_view strategy,
                   const BihConfig& config) {
#if BIHRT_WITH_EMBREE
  auto made = strategy.starts_with("embree-") ? make_embree_strategy(strategy, animation(name))
                                              : make_strategy(strategy, animation(name), config);
#else
  auto made = make_strategy(strategy, animation(name), config);
#endif
  if (!made) return bench::fail_check(state, made.error().message);
  prepare(state, name, **made);
  if (const auto* refit = dynamic_cast<const RefitStrategy*>(made->get()))
    state.counters["rebuilds"] = double(refit->rebuilds());
}

/// The tree alone over fixed boxes (the refs are copied back each iteration, untimed).
void tree_only(benchmark::State& state, const std::string& name) {
  const Animation& anim = animation(name);
  std::vector<Vec3> positions(anim.vertex_count());
  anim.blend_positions(0.5f, positions);
  std::vector<PrimRef> original, refs;
  make_prim_refs(anim.faces(), positions, original);
  BihTree tree;
  for (auto _ : state) {
    state.PauseTiming();
    refs = original;
    state.ResumeTiming();
    build_bih(refs, {}, tree);
    benchmark::DoNotOptimize(tree.node_count);
  }
  report_triangles(state, anim.triangle_count());
}

/// The empty-space cut step alone on eager's tree (the uncut tree is copied back each
/// iteration, untimed).
void cuts_only(benchmark::State& state, const std::string& name) {
  const Animation& anim = animation(name);
  BihConfig uncut;
  uncut.cuts.max_cuts_per_node = 0;
  EagerStrategy eager(anim, uncut);
  eager.prepare(0.5f);
  BihTree tree = eager.tree();
  EmptySpaceCutScratch scratch;
  for (auto _ : state) {
    state.PauseTiming();
    tree.nodes.resize(std::max(tree.nodes.size(), eager.tree().nodes.size()));
    std::copy_n(eager.tree().nodes.begin(), eager.tree().node_slots, tree.nodes.begin());
    tree.node_count = eager.tree().node_count;
    tree.node_slots = eager.tree().node_slots;
    state.ResumeTiming();
    add_empty_space_cuts(tree, eager.leaf_triangles(), BihConfig{}.cuts, scratch);
    benchmark::DoNotOptimize(tree.node_count);
  }
  report_triangles(state, anim.triangle_count());
}

/// The one-time cost of the precomputed strategy: all K-1 pair trees.
void precomputed_setup(benchmark::State& state, const std::string& name, SplitHeuristic h) {
  const Animation& anim = animation(name);
  BihConfig config;
  config.heuristic = h;
  for (auto _ : state) {
    PrecomputedStrategy precomputed(anim, config);
    benchmark::DoNotOptimize(precomputed.memory_bytes());
  }
  report_triangles(state, anim.triangle_count() * anim.pair_count());
}

/// A precomputed-sah pair tree blended to a frame's time (pair_tree_snapshot.hpp), at the
/// frame times `bihrt bench` plays: what a frame that traces many rays pays before the first.
void snapshot(benchmark::State& state, const std::string& name) {
  constexpr float kFrameStep = 0.25f;
  const Animation& anim = animation(name);
  BihConfig config;
  config.heuristic = SplitHeuristic::kSah;
  const PrecomputedStrategy precomputed(anim, config);
  PairTreeSnapshot frozen;
  float time = 0.0f, taken = 0.0f;
  KeyframeTime at;
  for (auto _ : state) {
    at = anim.locate(time);
    frozen.take(precomputed.nodes_at(at), precomputed.triangles_at(at), at);
    benchmark::ClobberMemory();
    taken = time;
    time = time + kFrameStep > anim.duration() ? 0.0f : time + kFrameStep;
  }
  const std::string wrong = check_hits(anim, taken, true, [&](const Ray& ray) {
    return intersect_triangles(frozen.nodes(), precomputed.tree_at(at).bounds,
                               frozen.triangles(precomputed.tree_at(at).prim_ids), ray);
  });
  if (!wrong.empty()) return bench::fail_check(state, wrong);
  report_triangles(state, anim.triangle_count());
}

void register_all() {
  std::vector<std::string> names;
  if (smoke()) {
    names = {"doll"};
  } else {
    for (const auto& info : builtin_animations()) names.emplace_back(info.name);
  }
  for (const std::string& name : names) {
    for (std::string_view strategy : kPreparedStrategies)
      benchmark::RegisterBenchmark(("prepare/" + std::string(strategy) + "/" + name).c_str(),
                                   prepare_named, name, strategy, BihConfig{})
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    BihConfig uncut;
    uncut.cuts.max_cuts_per_node = 0;
    for (std::string_view strategy : {"eager", "refit"})
      benchmark::RegisterBenchmark(
          ("prepare/" + std::string(strategy) + "-without-cuts/" + name).c_str(), prepare_named,
          name, strategy, uncut)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    benchmark::RegisterBenchmark(("cuts_only/" + name).c_str(), cuts_only, name)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("tree_only/" + name).c_str(), tree_only, name)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("snapshot/" + name).c_str(), snapshot, name)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("precomputed_setup_global/" + name).c_str(), precomputed_setup,
                                 name, SplitHeuristic::kGlobal)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(smoke() ? 1 : 3);
    benchmark::RegisterBenchmark(("precomputed_setup_sah/" + name).c_str(), precomputed_setup, name,
                                 SplitHeuristic::kSah)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(smoke() ? 1 : 3);
  }
}

}  // namespace
}  // namespace bihrt

int main(int argc, char** argv) {
  return bihrt::bench::run_registered_benchmarks(argc, argv, bihrt::register_all);
}
