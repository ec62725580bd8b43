// bihrt trace ANIM --strategy S --time T --rays RAYS.bin --hits HITS.bin: a batch nearest-hit
// query that any program can drive through two binary files (formats in README and
// include/bihrt/io/ray_file.hpp).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "animation_options.hpp"
#include "bihrt/io/animation_source.hpp"
#include "bihrt/io/ray_file.hpp"
#include "cli.hpp"
#include "strategy_options.hpp"

namespace bihrt::cli {

namespace {

struct TraceOptions {
  std::string animation;
  LoadOptions load;
  StrategyOptions strategy;
  float time = 0.0f;
  std::string rays_path;
  std::string hits_path;
  bool quiet = false;
};

void run_trace(const TraceOptions& options) {
  const LoadedAnimation loaded = take(load_animation(options.animation, options.load));
  const Animation& animation = loaded.animation;
  check_time_in_animation(options.time, animation);
  const std::vector<Ray> rays = take(read_ray_file(options.rays_path));
  auto strategy = make_any_strategy(options.strategy.strategy, animation, options.strategy.bih);

  const auto start = std::chrono::steady_clock::now();
  strategy->prepare(options.time);
  const auto prepared = std::chrono::steady_clock::now();
  std::vector<Hit> hits(rays.size());
  // Chunks of rays go through the batch entry point, so packet strategies can use packets.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 256), [&](const auto& r) {
    strategy->intersect_batch(std::span(rays).subspan(r.begin(), r.size()),
                              std::span(hits).subspan(r.begin(), r.size()));
  });
  const auto traced = std::chrono::steady_clock::now();
  take(write_hit_file(options.hits_path, hits));

  if (options.quiet) return;
  std::size_t found = 0;
  for (const Hit& h : hits) found += h.found();
  const double prepare_ms = std::chrono::duration<double, std::milli>(prepared - start).count();
  const double trace_ms = std::chrono::duration<double, std::milli>(traced - prepared).count();
  std::fprintf(stderr,
               "bihrt: %zu rays, %zu hits; %s prepare %.2f ms, trace %.2f ms (%.2f Mrays/s)\n",
               rays.size(), found, std::string(strategy->name()).c_str(), prepare_ms, trace_ms,
               trace_ms > 0 ? double(rays.size()) / trace_ms / 1e3 : 0.0);
}

void add_trace(CLI::App& app) {
  auto options = std::make_shared<TraceOptions>();
  CLI::App* command = app.add_subcommand(
      "trace",
      "Answer a batch of rays from a file: nearest hit of each ray at animation time T.\n"
      "RAYS: little-endian float32 x 8 per ray (ox oy oz dx dy dz tmin tmax).\n"
      "HITS: 16 bytes per ray: float32 t, uint32 prim, float32 u, float32 v\n"
      "(miss: t = inf, prim = 0xFFFFFFFF; u, v weight the triangle's 2nd and 3rd vertex)");
  command->add_option("animation", options->animation, kAnimationHelp)->required();
  add_load_options(*command, options->load);
  add_strategy_options(*command, options->strategy);
  command->add_option("-t,--time", options->time, "Animation time in keyframes, in [0, K-1]")
      ->capture_default_str();
  command->add_option("--rays", options->rays_path, "Input ray file")->required();
  command->add_option("--hits", options->hits_path, "Output hit file (written whole or not at all)")
      ->required();
  command->add_flag("-q,--quiet", options->quiet, "Do not print the summary line");
  command->callback([options] { run_trace(*options); });
}

const CommandRegistration registration(40, add_trace);

}  // namespace

}  // namespace bihrt::cli
