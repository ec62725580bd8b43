// Tracing speed, in million rays per second, on each built-in animation: single rays (the
// scalar path) against 8-lane (AVX2) and 16-lane (AVX-512) packets, through the eager tree of
// one frame, the lazy one (built by the first run) and the precomputed-sah pair tree, one
// thread, with Embree's refitted and motion scenes beside them on the same rays (Embree's own
// 16-wide packet kernels). bihrt's rows also give the work a ray costs in the tree (nodes/ray,
// tris/ray: nearest-hit traversal, for occlusion rays too, as an upper bound).
//   trace/...      primary rays of an 800x800 image (BIHRT_BENCH_SIZE=N: NxN), framed as
//                  `bihrt bench` frames the animation, in the renderer's tile and block order
//                  and batches of one tile;
//   occlusion/...  one ambient occlusion ray per primary hit, as the renderer makes them (a
//                  cosine-weighted direction, a tenth of the scene's diagonal long): the
//                  incoherent rays, in batches of one tile's hits;
//   shadow/...     one shadow ray per primary hit that faces the key light, from just off the
//                  surface to the light, as the renderer makes them (by the geometric normal):
//                  coherent any-hit rays, in batches of one tile's.
//
// Each run checks what it timed: every ray's answer (the triangle hit, or whether the ray is
// blocked) must equal the scalar path's, or the run fails; Embree's must equal eager's on all
// but a few edge-grazing rays. Compare paths within one run, e.g.
//   trace_bench --benchmark_filter='/fairy' --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bench_check.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/render/shading.hpp"
#include "bihrt/simd/isa.hpp"
#include "bihrt/strategies.hpp"
#ifdef BIHRT_WITH_EMBREE
#include "bihrt/embree/embree_strategies.hpp"
#endif

namespace bihrt {
namespace {

constexpr float kTime = 2.5f;  // between keyframes, so the blend is real
constexpr int kTile = 16;
constexpr std::size_t kTileRays = kTile * kTile;

bool smoke() {
  return std::getenv("BIHRT_BENCH_SMOKE") != nullptr;
}

/// The image's side: 800, or BIHRT_BENCH_SIZE (the bench's other size is 200, where fewer
/// rays share each node and the rays of a packet part sooner).
int image_side() {
  if (smoke()) return 32;
  const char* size = std::getenv("BIHRT_BENCH_SIZE");
  const int side = size != nullptr ? std::atoi(size) : 0;
  return side >= kTile ? side - side % kTile : 800;
}

struct Scene {
  Animation animation;
  std::vector<Ray> rays;  // tile by tile, 4x4 blocks inside a tile, as the renderer orders them
  /// Secondary rays from the primary hits, in the primary rays' order, in batches of a tile's.
  struct AnyHitRays {
    std::vector<Ray> rays;
    std::vector<std::size_t> tile_starts;  // of each tile's rays, and the end
  };
  AnyHitRays occlusion;  // one per hit
  AnyHitRays shadow;     // one per hit facing the key light
};

/// The camera of the bench: the animation framed as `bihrt bench` frames it.
PinholeCamera bench_camera(const Animation& animation, const std::string& name) {
  const int size = image_side();
  auto camera = PinholeCamera::create(
      frame_bounds(animation.union_bounds(), 1.0f, find_builtin_animation(name)->view_distance),
      size, size);
  if (!camera) std::abort();
  return std::move(camera).value();
}

/// Camera rays of the whole image, in the renderer's order.
std::vector<Ray> primary_rays(const PinholeCamera& camera) {
  const int size = image_side();
  std::vector<Ray> rays;
  for (int ty = 0; ty < size; ty += kTile)
    for (int tx = 0; tx < size; tx += kTile)
      for (int by = ty; by < ty + kTile; by += 4)
        for (int bx = tx; bx < tx + kTile; bx += 4)
          for (int y = by; y < by + 4; ++y)
            for (int x = bx; x < bx + 4; ++x) rays.push_back(camera.primary_ray(x, y, kTime));
  return rays;
}

/// One ambient occlusion ray per primary hit, made as Renderer makes them (around the
/// geometric normal, turned to face the eye, from a point just above the surface), and a
/// shadow ray from that point to the key light where the normal faces it.
void add_secondary_rays(Scene& scene, const PinholeCamera& camera) {
  const Vec3 key_light = key_light_of(camera);
  const Animation& animation = scene.animation;
  auto eager = make_strategy("eager", animation);
  if (!eager) std::abort();
  (*eager)->prepare(kTime);
  const KeyframeTime at = animation.locate(kTime);
  const auto start = animation.pair_start(at.pair);
  const auto end = animation.pair_end(at.pair);
  const float diagonal = animation.union_bounds().diagonal();
  std::vector<Hit> hits(kTileRays);
  for (std::size_t first = 0; first < scene.rays.size(); first += kTileRays) {
    const std::span<const Ray> tile = std::span(scene.rays).subspan(first, kTileRays);
    (*eager)->intersect_batch(tile, hits);
    scene.occlusion.tile_starts.push_back(scene.occlusion.rays.size());
    scene.shadow.tile_starts.push_back(scene.shadow.rays.size());
    for (std::size_t i = 0; i < tile.size(); ++i) {
      if (!hits[i].found()) continue;
      const Face& face = animation.faces()[hits[i].prim];
      const auto corner = [&](int k) { return lerp(start[face[k]], end[face[k]], at.t); };
      Vec3 normal = normalize(cross(corner(1) - corner(0), corner(2) - corner(0)));
      if (dot(normal, tile[i].direction) > 0.0f) normal = -normal;
      const auto pixel = static_cast<std::uint32_t>(first + i);
      const Vec3 origin =
          tile[i].origin + hits[i].t * tile[i].direction + normal * (1e-4f * diagonal);
      const Vec3 direction =
          cosine_hemisphere(normal, hash_to_unit(pixel, 0, 0), hash_to_unit(pixel, 0, 1));
      scene.occlusion.rays.push_back(Ray{origin, direction, 0.0f, 0.1f * diagonal, kTime});
      const Vec3 to_light = key_light - origin;
      if (dot(to_light, normal) > 0.0f)
        scene.shadow.rays.push_back(Ray{origin, to_light, 0.0f, 1.0f, kTime});
    }
  }
  scene.occlusion.tile_starts.push_back(scene.occlusion.rays.size());
  scene.shadow.tile_starts.push_back(scene.shadow.rays.size());
}

const Scene& scene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Scene>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  auto made = make_builtin_animation(name);
  if (!made) std::abort();
  slot = std::make_unique<Scene>(Scene{std::move(made).value(), {}, {}, {}});
  const PinholeCamera camera = bench_camera(slot->animation, name);
  slot->rays = primary_rays(camera);
  add_secondary_rays(*slot, camera);
  return *slot;
}

/// The rays one benchmark traces, and each ray's answer (the triangle hit, or whether the ray
/// is blocked) for the checks.
struct Workload {
  virtual ~Workload() = default;
  virtual void run(const Strategy& strategy) = 0;
  virtual std::vector<std::uint32_t> answers() const = 0;
  virtual std::span<const Ray> rays() const = 0;
};

struct PrimaryWorkload final : Workload {
  explicit PrimaryWorkload(const Scene& s) : primary(s.rays), hits(s.rays.size()) {}
  void run(const Strategy& strategy) override {
    const std::span<const Ray> all(primary);
    for (std::size_t first = 0; first < primary.size(); first += kTileRays)
      strategy.intersect_batch(all.subspan(first, kTileRays),
                               std::span(hits).subspan(first, kTileRays));
  }
  std::vector<std::uint32_t> answers() const override {
    std::vector<std::uint32_t> prims;
    for (const Hit& hit : hits) prims.push_back(hit.prim);
    return prims;
  }
  std::span<const Ray> rays() const override { return primary; }
  const std::vector<Ray>& primary;
  std::vector<Hit> hits;
};

struct AnyHitWorkload final : Workload {
  explicit AnyHitWorkload(const Scene::AnyHitRays& r) : secondary(r), occluded(r.rays.size()) {}
  void run(const Strategy& strategy) override {
    const std::span<const Ray> all(secondary.rays);
    const std::vector<std::size_t>& starts = secondary.tile_starts;
    for (std::size_t tile = 0; tile + 1 < starts.size(); ++tile) {
      const std::size_t first = starts[tile], count = starts[tile + 1] - first;
      strategy.occluded_batch(all.subspan(first, count), std::span(occluded).subspan(first, count));
    }
  }
  std::vector<std::uint32_t> answers() const override { return {occluded.begin(), occluded.end()}; }
  std::span<const Ray> rays() const override { return secondary.rays; }
  const Scene::AnyHitRays& secondary;
  std::vector<std::uint8_t> occluded;
};

enum class Query { kPrimary, kOcclusion, kShadow };

std::string_view query_name(Query query) {
  switch (query) {
    case Query::kPrimary:
      return "trace";
    case Query::kOcclusion:
      return "occlusion";
    case Query::kShadow:
      break;
  }
  return "shadow";
}

std::unique_ptr<Workload> make_workload(Query query, const Scene& s) {
  if (query == Query::kPrimary) return std::make_unique<PrimaryWorkload>(s);
  return std::make_unique<AnyHitWorkload>(query == Query::kOcclusion ? s.occlusion : s.shadow);
}

std::size_t count_differences(const std::vector<std::uint32_t>& a,
                              const std::vector<std::uint32_t>& b) {
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  return differ;
}

Result<std::unique_ptr<Strategy>> make_any_strategy(std::string_view name,
                                                    const Animation& animation) {
#ifdef BIHRT_WITH_EMBREE
  if (name.starts_with("embree-")) return make_embree_strategy(name, animation);
#endif
  // Eager's tree cut in every frame: one frame of this bench's occlusion rays is too few for
  // the cuts to pay (EmptySpaceCutConfig::min_rays_per_triangle), which a frame of the
  // renderer's primary, shadow and AO rays together is not; the kernels are measured on the
  // trees a playback traces.
  BihConfig config;
  config.cuts.min_rays_per_triangle = 0;
  return make_strategy(name, animation, config);
}

bool is_embree(std::string_view strategy) {
  return strategy.starts_with("embree-");
}

void trace(benchmark::State& state, Query query, const std::string& name,
           std::string_view strategy_name, Isa isa) {
  // Not a failure: this CPU cannot run the path, and the others are still measured.
  if (!isa_supported(isa)) return state.SkipWithError("path not supported on this CPU");
  const Scene& s = scene(name);
  auto strategy = make_any_strategy(strategy_name, s.animation);
  if (!strategy) return bench::fail_check(state, strategy.error().message);
  const auto work = make_workload(query, s);
  // One frame's rays, then prepared again as a playback's second frame is: a precomputed tree
  // then blends itself to the frame's time (pair_tree_snapshot.hpp), as in every frame after.
  (*strategy)->prepare(kTime);
  work->run(**strategy);
  (*strategy)->prepare(kTime);
  // The reference is bihrt's scalar path through the same strategy (whose first run also
  // builds the lazy tree, outside the timing); Embree is held to eager's.
  std::unique_ptr<Strategy> eager;
  if (is_embree(strategy_name)) {
    auto made = make_strategy("eager", s.animation);
    if (!made) return bench::fail_check(state, made.error().message);
    eager = std::move(made).value();
    eager->prepare(kTime);
  }
  std::vector<std::uint32_t> reference;
  {
    const ScopedIsa scalar(Isa::kScalar);
    work->run(eager ? *eager : **strategy);
    reference = work->answers();
  }
  const ScopedIsa path(isa);
  for (auto _ : state) {
    work->run(**strategy);
    benchmark::ClobberMemory();
  }
  const std::size_t differ = count_differences(work->answers(), reference);
  // bihrt's paths agree bit for bit; Embree's different (not watertight) triangle test may
  // part ways on a ray that grazes an edge, but not on more than a few in a thousand.
  const std::size_t allowed = is_embree(strategy_name) ? reference.size() / 200 : 0;
  if (differ > allowed) return bench::fail_check(state, "answers differ from the scalar path");
  state.counters["Mrays/s"] = benchmark::Counter(double(reference.size()) * 1e-6,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  if (is_embree(strategy_name)) {
    state.counters["differ"] = double(differ);
    return;
  }
  // What the tree makes a ray cost (nearest-hit traversal, for occlusion rays too: an upper
  // bound of their any-hit work).
  const TraversalCounts counts = (*strategy)->count_traversal(work->rays());
  const double rays = double(std::max<std::uint64_t>(counts.rays, 1));
  state.counters["nodes/ray"] = double(counts.nodes) / rays;
  state.counters["tris/ray"] = double(counts.triangles) / rays;
}

void register_one(Query query, std::string_view strategy, std::string_view path, Isa isa,
                  const std::string& name) {
  const std::string label = std::string(query_name(query)) + "/" + std::string(strategy) + "/" +
                            std::string(path) + "/" + name;
  benchmark::RegisterBenchmark(
      label.c_str(), [=](benchmark::State& state) { trace(state, query, name, strategy, isa); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

void register_all() {
  const std::vector<std::string> names =
      smoke() ? std::vector<std::string>{"doll"}
              : std::vector<std::string>{"doll", "hand", "ben", "fairy"};
  for (const Query query : {Query::kPrimary, Query::kOcclusion, Query::kShadow}) {
    for (const std::string_view strategy : {"eager", "lazy", "precomputed-sah"})
      for (const Isa isa : {Isa::kScalar, Isa::kAvx2, Isa::kAvx512})
        for (const std::string& name : names)
          register_one(query, strategy, isa_name(isa), isa, name);
#ifdef BIHRT_WITH_EMBREE
    for (const std::string_view strategy : {"embree-refit", "embree-motion"})
      for (const std::string& name : names)
        register_one(query, strategy, "embree", Isa::kScalar, name);
#endif
  }
}

}  // namespace
}  // namespace bihrt

int main(int argc, char** argv) {
  return bihrt::bench::run_registered_benchmarks(argc, argv, bihrt::register_all);
}
