// Keyframe-pair trees built better: the primary rays' trace time through precomputed and
// precomputed-sah with today's trees (one tree per pair, union-box splits) against the
// temporal SAH (--temporal-sah 3), four sub-intervals per pair (--sub-intervals 4) and
// --sub-intervals auto, on each built-in and on the hand keeping every 8th keyframe ("hand8":
// large motion per keyframe).
//
// One iteration renders the frames `bihrt bench` plays (4 per keyframe interval, at most 24) at
// 800x800 on every core through the setting's trees and through today's, frame by frame, which
// goes first alternating, and counts only the trace time (manual time, the setting's; the
// shading is the same for every tree). `vs_union` is the setting's trace time over today's in
// the same frames: on a shared machine, whose speed drifts by more than these settings change,
// only a ratio taken that close in time means anything. E.g.
//   pair_tree_bench --benchmark_filter='/hand8$' --benchmark_repetitions=5
//                   --benchmark_report_aggregates_only=true
// Each run checks what it timed: every frame's per-pixel hit triangles must equal eager's
// (the renderer's checksum), as `bihrt bench` requires. setup_ms and MB are the one-time build
// and the memory of all the setting's trees.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "bench_check.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/strategies.hpp"

namespace bihrt {
namespace {

bool smoke() {
  return std::getenv("BIHRT_BENCH_SMOKE") != nullptr;
}

/// An animation, the frame times the bench plays, and eager's checksum of each frame.
struct Scene {
  Animation animation;
  float view_distance = 1.0f;
  std::vector<float> times;
  std::vector<std::uint64_t> checksums;
};

/// Every `step`-th keyframe of `animation`: the same motion in fewer, larger steps.
Animation every_nth_keyframe(const Animation& animation, std::size_t step) {
  std::vector<std::vector<Vec3>> keyframes;
  for (std::size_t k = 0; k < animation.keyframe_count(); k += step)
    keyframes.emplace_back(animation.keyframe(k).begin(), animation.keyframe(k).end());
  auto made = Animation::create(
      std::vector<Face>(animation.faces().begin(), animation.faces().end()), std::move(keyframes));
  if (!made) std::abort();
  return std::move(made).value();
}

Renderer make_renderer(const Scene& s) {
  RenderOptions options;
  options.width = options.height = smoke() ? 32 : 800;
  auto renderer = Renderer::create(
      s.animation, frame_bounds(s.animation.union_bounds(), 1.0f, s.view_distance), options);
  if (!renderer) std::abort();
  return std::move(renderer).value();
}

const Scene& scene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Scene>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  const bool every_8th = name == "hand8";
  const std::string builtin = every_8th ? "hand" : name;
  auto made = make_builtin_animation(builtin);
  if (!made) std::abort();
  slot = std::make_unique<Scene>(
      Scene{every_8th ? every_nth_keyframe(*made, 8) : std::move(made).value(),
            find_builtin_animation(builtin)->view_distance,
            {},
            {}});
  const Animation& animation = slot->animation;
  const std::size_t frames =
      std::min<std::size_t>(smoke() ? 2 : 24, 4 * animation.pair_count() + 1);
  for (std::size_t i = 0; i < frames; ++i)
    slot->times.push_back(animation.duration() * float(i) / float(frames - 1));
  auto eager = make_strategy("eager", animation);
  if (!eager) std::abort();
  Renderer renderer = make_renderer(*slot);
  for (const float time : slot->times) {
    (*eager)->prepare(time);
    slot->checksums.push_back(renderer.render(**eager, time).checksum);
  }
  return *slot;
}

/// A way of building the pair trees, as its command-line flags set it.
struct PairTreeSetting {
  std::string_view label;
  std::uint32_t temporal_sah_samples;
  std::uint32_t sub_intervals;
};

constexpr PairTreeSetting kSettings[] = {
    {"union", 0, 1}, {"tsah3", 3, 1}, {"sub4", 0, 4}, {"subauto", 0, kAutoSubIntervals}};

/// The strategy of `label` over `s` with `setting`'s trees, built by the first run that needs
/// it: the other runs and the repetitions reuse it instead of building its trees again.
Strategy* pair_trees(const std::string& label, const Scene& s, std::string_view strategy_name,
                     const PairTreeSetting& setting, std::string& error) {
  static std::map<std::string, std::unique_ptr<Strategy>> cache;
  auto& slot = cache[label];
  if (slot) return slot.get();
  BihConfig config;
  config.temporal_sah_samples = setting.temporal_sah_samples;
  config.sub_intervals = setting.sub_intervals;
  auto made = make_strategy(strategy_name, s.animation, config);
  if (!made) {
    error = made.error().message;
    return nullptr;
  }
  slot = std::move(made).value();
  return slot.get();
}

void trace_frames(benchmark::State& state, const std::string& name, std::string_view strategy_name,
                  const PairTreeSetting& setting) {
  const Scene& s = scene(name);
  std::string error;
  const std::string prefix = std::string(strategy_name) + "/" + name + "/";
  Strategy* trees =
      pair_trees(prefix + std::string(setting.label), s, strategy_name, setting, error);
  Strategy* today = pair_trees(prefix + "union", s, strategy_name, kSettings[0], error);
  if (!trees || !today) return bench::fail_check(state, error);
  Renderer renderer = make_renderer(s);
  // Renders frame f through `strategy` and returns its trace ms, or a negative value if its
  // hits are not eager's.
  const auto trace = [&](Strategy& strategy, std::size_t f) {
    strategy.prepare(s.times[f]);
    const FrameStats frame = renderer.render(strategy, s.times[f]);
    return frame.checksum == s.checksums[f] ? frame.trace_ms : -1.0;
  };
  double setting_ms = 0.0, today_ms = 0.0;
  std::size_t round = 0;
  for (auto _ : state) {
    double iteration_ms = 0.0;
    for (std::size_t f = 0; f < s.times.size(); ++f) {
      const bool setting_first = (f + round) % 2 == 0;
      const double first = trace(setting_first ? *trees : *today, f);
      const double second = trace(setting_first ? *today : *trees, f);
      if (first < 0.0 || second < 0.0)
        return bench::fail_check(state, "a frame's hits differ from eager's");
      iteration_ms += setting_first ? first : second;
      today_ms += setting_first ? second : first;
    }
    setting_ms += iteration_ms;
    ++round;
    state.SetIterationTime(iteration_ms / 1000.0);
  }
  state.counters["vs_union"] = today_ms > 0.0 ? setting_ms / today_ms : 1.0;
  state.counters["setup_ms"] = trees->setup_ms();
  state.counters["MB"] = double(trees->memory_bytes()) / 1e6;
}

void register_all() {
  const std::vector<std::string> names =
      smoke() ? std::vector<std::string>{"doll"}
              : std::vector<std::string>{"doll", "hand", "ben", "fairy", "hand8"};
  for (const std::string_view strategy : {"precomputed", "precomputed-sah"})
    for (const PairTreeSetting& setting : std::span(kSettings).subspan(1))
      for (const std::string& name : names) {
        const std::string label =
            "pairs/" + std::string(strategy) + "/" + std::string(setting.label) + "/" + name;
        benchmark::RegisterBenchmark(
            label.c_str(),
            [=](benchmark::State& state) { trace_frames(state, name, strategy, setting); })
            ->Unit(benchmark::kMillisecond)
            ->UseManualTime();
      }
}

}  // namespace
}  // namespace bihrt

int main(int argc, char** argv) {
  return bihrt::bench::run_registered_benchmarks(argc, argv, bihrt::register_all);
}
