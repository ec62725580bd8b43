#include "bihrt/bench/bench_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>

#include "bihrt/render/camera.hpp"

namespace bihrt {

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

std::size_t absolute_difference(std::uint64_t a, std::uint64_t b) {
  return static_cast<std::size_t>(a > b ? a - b : b - a);
}

std::string format_time(float time) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", double(time));
  return text;
}

// A strategy made once per scene, or why it could not be.
struct MadeStrategy {
  std::unique_ptr<Strategy> strategy;
  double setup_ms = 0.0;
  std::string error;
};

MadeStrategy make_timed(const StrategyFactory& factory, std::string_view name,
                        const Animation& animation) {
  const auto start = Clock::now();
  Result<std::unique_ptr<Strategy>> made = factory(name, animation);
  MadeStrategy out;
  out.setup_ms = milliseconds(start, Clock::now());
  if (made)
    out.strategy = std::move(made).value();
  else
    out.error = "cannot make strategy: " + made.error().message;
  return out;
}

// What the reference strategy hit in every frame of its first playback.
struct ReferenceFrames {
  std::vector<std::vector<std::uint32_t>> prim_ids;
  std::vector<std::uint64_t> hits;
  std::vector<std::uint64_t> checksums;

  void add(std::span<const std::uint32_t> frame_prim_ids, const FrameStats& stats) {
    prim_ids.emplace_back(frame_prim_ids.begin(), frame_prim_ids.end());
    hits.push_back(stats.primary_hits);
    checksums.push_back(stats.checksum);
  }
};

// Judges one strategy's frames against the reference's, frame by frame, keeping the first
// failure as the row's message.
class FrameChecker {
 public:
  FrameChecker(const ReferenceFrames* reference, std::string reference_name, bool exact,
               std::size_t tolerance, BenchRow& row)
      : reference_(reference),
        reference_name_(std::move(reference_name)),
        exact_(exact),
        tolerance_(tolerance),
        row_(row) {}

  void check(std::size_t frame, float time, std::span<const std::uint32_t> prim_ids,
             const FrameStats& stats) {
    if (reference_ == nullptr) return;
    const std::span<const std::uint32_t> expected = reference_->prim_ids[frame];
    std::size_t differing = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) differing += expected[i] != prim_ids[i];
    const std::size_t hit_difference =
        absolute_difference(stats.primary_hits, reference_->hits[frame]);
    row_.max_pixels_differing = std::max(row_.max_pixels_differing, differing);
    row_.max_hits_differing = std::max(row_.max_hits_differing, hit_difference);
    if (!row_.failure.empty()) return;
    const std::string at = "frame " + std::to_string(frame) + " (T=" + format_time(time) + "): ";
    if (exact_ && stats.checksum != reference_->checksums[frame])
      fail(at + "checksum differs from " + reference_name_ + "'s, which it must equal (" +
           std::to_string(differing) + " pixels differ, " + std::to_string(stats.primary_hits) +
           " hits vs " + std::to_string(reference_->hits[frame]) + ")");
    else if (differing > tolerance_)
      fail(at + std::to_string(differing) + " pixels hit other triangles than " + reference_name_ +
           "'s (" + std::to_string(stats.primary_hits) + " hits vs " +
           std::to_string(reference_->hits[frame]) + "; at most " + std::to_string(tolerance_) +
           " may differ)");
  }

  /// A later repetition must hit exactly what the first did.
  void check_repeat(std::size_t rep, std::size_t frame, float time, std::uint64_t checksum,
                    std::uint64_t first_checksum) {
    if (checksum == first_checksum || !row_.failure.empty()) return;
    fail("repetition " + std::to_string(rep + 1) + ", frame " + std::to_string(frame) +
         " (T=" + format_time(time) + "): checksum differs from the first repetition's");
  }

 private:
  void fail(std::string message) {
    row_.checksum_ok = false;
    row_.failure = std::move(message);
  }

  const ReferenceFrames* reference_;
  std::string reference_name_;
  bool exact_;
  std::size_t tolerance_;
  BenchRow& row_;
};

// One frame: prepare(T), then trace and shade. Only this is timed; checking and bookkeeping
// come after it.
struct TimedFrame {
  double total_ms = 0.0;
  double prepare_ms = 0.0;
  FrameStats stats;
  FrameCounters counters;
};

TimedFrame play_frame(Strategy& strategy, Renderer& renderer, float time) {
  TimedFrame frame;
  const auto start = Clock::now();
  strategy.prepare(time);
  const auto prepared = Clock::now();
  frame.stats = renderer.render(strategy, time);
  const auto rendered = Clock::now();
  frame.total_ms = milliseconds(start, rendered);
  frame.prepare_ms = milliseconds(start, prepared);
  frame.counters = strategy.frame_counters();
  return frame;
}

// The traversal work of a sample of the frame's primary rays (untimed).
TraversalCounts count_frame(const Strategy& strategy, const Renderer& renderer, float time,
                            std::vector<Ray>& rays) {
  const PinholeCamera& camera = renderer.camera();
  rays.clear();
  for (int y = kCountedPixelStride / 2; y < camera.height(); y += kCountedPixelStride)
    for (int x = kCountedPixelStride / 2; x < camera.width(); x += kCountedPixelStride)
      rays.push_back(camera.primary_ray(x, y, time));
  return strategy.count_traversal(rays);
}

// The sums over the frames of one playback.
struct Playback {
  double total_ms = 0.0;
  double prepare_ms = 0.0;
  double trace_ms = 0.0;
  double shade_ms = 0.0;
  double nodes_built = 0.0;
  double sorted_fraction = 0.0;

  void add(const TimedFrame& frame) {
    total_ms += frame.total_ms;
    prepare_ms += frame.prepare_ms;
    trace_ms += frame.stats.trace_ms;
    shade_ms += frame.stats.shade_ms;
    nodes_built += double(frame.counters.nodes_built);
    if (frame.counters.prims_total > 0)
      sorted_fraction +=
          double(frame.counters.prims_in_leaves) / double(frame.counters.prims_total);
  }
};

// The row's per-frame figures from the playback with the median total time: one consistent
// playback rather than medians of each figure taken from different ones.
void fill_figures(std::span<const Playback> playbacks, std::size_t frames, int rays_per_pixel,
                  BenchRow& row) {
  std::vector<std::size_t> order(playbacks.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return playbacks[a].total_ms < playbacks[b].total_ms;
  });
  const Playback& median = playbacks[order[(order.size() - 1) / 2]];
  const double n = double(frames);
  row.fps = median.total_ms > 0.0 ? n * 1000.0 / median.total_ms : 0.0;
  row.build_ms = median.prepare_ms / n;
  row.trace_ms = median.trace_ms / n;
  row.shade_ms = median.shade_ms / n;
  const double primary_rays = double(row.width) * double(row.height) * rays_per_pixel * n;
  row.mrays_per_s = median.trace_ms > 0.0 ? primary_rays / (median.trace_ms * 1000.0) : 0.0;
  row.nodes_built = median.nodes_built / n;
  row.sorted_fraction = median.sorted_fraction / n;
}

struct PlayContext {
  Renderer& renderer;
  std::span<const float> times;
  std::span<const CameraSpec> cameras;  ///< per frame
  const BenchConfig& config;
  const BenchProgress& progress;
};

void advance(const BenchProgress& progress) {
  if (progress) progress();
}

// The frames one strategy plays at one size: each repetition's, and its untimed one.
std::size_t frames_played(const BenchConfig& config, std::size_t frames) {
  return config.reps * (frames + 1);
}

// One strategy's playbacks at one image size, one repetition at a time, so that the
// repetitions of all strategies alternate (run_size()): a host whose speed drifts during the
// run (these machines are shared) then slows every strategy's median alike, where playing each
// strategy's repetitions back to back charged a slow minute to whichever strategies it met.
class Player {
 public:
  /// `record` (the reference's first playback) receives every frame's hits; `checker` judges
  /// every frame.
  Player(Strategy& strategy, const PlayContext& context, FrameChecker checker,
         ReferenceFrames* record, BenchRow& row)
      : strategy_(strategy),
        context_(context),
        checker_(std::move(checker)),
        record_(record),
        row_(row),
        playbacks_(context.config.reps),
        first_checksums_(context.times.size()) {}

  /// Repetition `rep`: one untimed frame, so that first-touch page faults, the first
  /// allocation of the tree, Embree's lazy start of its threads and the caches that the
  /// strategy played before left cold are not charged to it; then the timed playback.
  void play(std::size_t rep) {
    Renderer& renderer = context_.renderer;
    (void)renderer.set_camera(context_.cameras[0]);  // validated when the cameras were made
    (void)play_frame(strategy_, renderer, context_.times[0]);
    advance(context_.progress);
    row_.checksum = 0;
    row_.primary_hits = 0;
    for (std::size_t frame = 0; frame < context_.times.size(); ++frame) {
      const float time = context_.times[frame];
      (void)renderer.set_camera(context_.cameras[frame]);
      const TimedFrame timed = play_frame(strategy_, renderer, time);
      playbacks_[rep].add(timed);
      row_.has_counters = row_.has_counters || timed.counters.prims_total > 0;
      row_.memory_bytes = std::max(row_.memory_bytes, strategy_.memory_bytes());
      row_.checksum += timed.stats.checksum;
      row_.primary_hits += timed.stats.primary_hits;
      if (rep == 0) {
        first_checksums_[frame] = timed.stats.checksum;
        if (record_ != nullptr) record_->add(renderer.prim_ids(), timed.stats);
        checker_.check(frame, time, renderer.prim_ids(), timed.stats);
        if (std::string note = strategy_.frame_note(); !note.empty())
          row_.frame_notes.push_back(std::move(note));
        counts_ += count_frame(strategy_, renderer, time, counted_rays_);
      } else {
        checker_.check_repeat(rep, frame, time, timed.stats.checksum, first_checksums_[frame]);
      }
      advance(context_.progress);
    }
  }

  /// The row's figures, once every repetition has played.
  void finish() {
    fill_figures(playbacks_, context_.times.size(),
                 context_.renderer.motion_blurred() ? context_.config.render.samples : 1, row_);
    if (counts_.rays > 0) {
      row_.nodes_per_ray = double(counts_.nodes) / double(counts_.rays);
      row_.triangles_per_ray = double(counts_.triangles) / double(counts_.rays);
    }
  }

 private:
  Strategy& strategy_;
  const PlayContext& context_;
  FrameChecker checker_;
  ReferenceFrames* record_;
  BenchRow& row_;
  std::vector<Playback> playbacks_;
  std::vector<std::uint64_t> first_checksums_;
  TraversalCounts counts_;
  std::vector<Ray> counted_rays_;
};

Result<void> validate(std::span<const BenchScene> scenes, std::span<const std::string> strategies,
                      const BenchConfig& config) {
  if (scenes.empty()) return Error{"no scene to benchmark"};
  if (strategies.empty()) return Error{"no strategy to benchmark"};
  if (config.sizes.empty()) return Error{"no image size to benchmark"};
  if (config.reps < 1) return Error{"repetitions must be at least 1"};
  if (config.frames_per_key < 1) return Error{"frames per keyframe interval must be at least 1"};
  for (const BenchScene& scene : scenes)
    if (scene.animation == nullptr) return Error{"scene '" + scene.label + "' has no animation"};
  return {};
}

std::size_t reference_index(std::span<const std::string> strategies, const BenchCheck& check) {
  const auto found = std::find(strategies.begin(), strategies.end(), check.reference);
  return found == strategies.end() ? 0 : std::size_t(found - strategies.begin());
}

bool is_exact(const BenchCheck& check, const std::string& name) {
  return std::find(check.exact.begin(), check.exact.end(), name) != check.exact.end();
}

std::size_t pixel_tolerance(const BenchCheck& check, const BenchSize& size) {
  const double pixels = double(size.width) * double(size.height);
  return std::max(check.min_pixels, static_cast<std::size_t>(check.fraction * pixels));
}

BenchRow blank_row(const BenchScene& scene, const BenchSize& size, const std::string& name,
                   std::size_t frames, const BenchConfig& config) {
  BenchRow row;
  row.scene = scene.label;
  row.width = size.width;
  row.height = size.height;
  row.engine = std::string(engine_of(name));
  row.strategy = name;
  row.frames = frames;
  row.reps = config.reps;
  row.checksum_ok = true;
  return row;
}

// All strategies at one image size of one scene; the reference plays first so that the others
// can be checked against its frames.
Result<void> run_size(const BenchScene& scene, const BenchSize& size,
                      std::span<const std::string> names, std::span<MadeStrategy> made,
                      const BenchConfig& config, const BenchProgress& progress,
                      std::vector<BenchRow>& rows) {
  const Animation& animation = *scene.animation;
  RenderOptions options = config.render;
  options.width = size.width;
  options.height = size.height;
  const float aspect = float(size.width) / float(size.height);
  const std::vector<float> times = bench_frame_times(animation, config);
  const BBox bounds = animation.union_bounds();  // a pass over every keyframe's vertices
  std::vector<CameraSpec> cameras;
  for (std::size_t frame = 0; frame < times.size(); ++frame)
    cameras.push_back(
        bench_camera(config.camera_path, bounds, aspect, scene.view_distance, frame, times.size()));
  Result<Renderer> renderer = Renderer::create(animation, cameras[0], options);
  if (!renderer) return Error{scene.label + ": " + renderer.error().message};
  for (const CameraSpec& camera : cameras)
    if (auto moved = renderer->set_camera(camera); !moved)
      return Error{scene.label + ": " + moved.error().message};

  const PlayContext context{*renderer, times, cameras, config, progress};
  const std::size_t reference = reference_index(names, config.check);
  const std::string& reference_name = names[reference];
  const bool reference_made = made[reference].strategy != nullptr;
  ReferenceFrames frames;

  std::vector<std::size_t> order(names.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_partition(order.begin(), order.end(), [&](std::size_t i) { return i == reference; });
  std::vector<BenchRow> size_rows(names.size());
  std::vector<std::optional<Player>> players(names.size());
  for (const std::size_t i : order) {
    BenchRow& row = size_rows[i];
    row = blank_row(scene, size, names[i], times.size(), config);
    row.setup_ms = made[i].setup_ms;
    if (made[i].strategy && renderer->motion_blurred() && !made[i].strategy->traces_own_time()) {
      made[i].error = names[i] + " traces every ray at the frame's time: no motion blur";
      made[i].strategy.reset();
    }
    if (!made[i].strategy) {
      row.checksum_ok = false;
      row.failure = made[i].error;
      for (std::size_t k = 0; k < frames_played(config, times.size()); ++k) advance(progress);
      continue;
    }
    const bool is_reference = i == reference;
    if (!is_reference && !reference_made) {
      row.checksum_ok = false;
      row.failure = "not checked: the reference strategy " + reference_name + " could not be made";
    }
    const bool exact = is_exact(config.check, names[i]) && is_exact(config.check, reference_name);
    FrameChecker checker(is_reference || !reference_made ? nullptr : &frames, reference_name, exact,
                         pixel_tolerance(config.check, size), row);
    const bool record = is_reference && names.size() > 1;
    players[i].emplace(*made[i].strategy, context, std::move(checker), record ? &frames : nullptr,
                       row);
  }
  // The reference's first repetition comes first, so that the others' first ones are checked
  // against its frames.
  for (std::size_t rep = 0; rep < config.reps; ++rep)
    for (const std::size_t i : order)
      if (players[i]) players[i]->play(rep);
  for (std::optional<Player>& player : players)
    if (player) player->finish();
  for (BenchRow& row : size_rows) rows.push_back(std::move(row));
  return {};
}

}  // namespace

std::string_view engine_of(std::string_view strategy) {
  return strategy.substr(0, 6) == "embree" ? "embree" : "bihrt";
}

CameraSpec bench_camera(CameraPath path, const BBox& bounds, float aspect, float view_distance,
                        std::size_t frame, std::size_t frames) {
  if (path == CameraPath::kFixed || frames < 2) return frame_bounds(bounds, aspect, view_distance);
  const double along = double(frame) / double(frames - 1);
  const double scale = std::pow(double(kFlyNearest) / double(kFlyFarthest), along);
  return frame_bounds(bounds, aspect, view_distance * kFlyFarthest * float(scale));
}

std::vector<float> bench_frame_times(const Animation& animation, const BenchConfig& config) {
  const float duration = animation.duration();
  const std::size_t per_key = std::max<std::size_t>(config.frames_per_key, 1);
  const std::size_t intervals = animation.keyframe_count() - 1;
  std::vector<float> times;
  if (config.max_frames > 0 && intervals * per_key + 1 > config.max_frames) {
    const std::size_t n = config.max_frames;
    for (std::size_t i = 0; i < n; ++i)
      times.push_back(n == 1 ? 0.0f : std::min(duration, duration * float(i) / float(n - 1)));
    return times;
  }
  for (std::size_t i = 0; i <= intervals * per_key; ++i)
    times.push_back(std::min(duration, float(i) / float(per_key)));
  return times;
}

std::size_t bench_total_frames(std::span<const BenchScene> scenes, std::size_t strategy_count,
                               const BenchConfig& config) {
  std::size_t total = 0;
  for (const BenchScene& scene : scenes) {
    if (scene.animation == nullptr) continue;
    const std::size_t frames = bench_frame_times(*scene.animation, config).size();
    total += config.sizes.size() * strategy_count * frames_played(config, frames);
  }
  return total;
}

Result<std::vector<BenchRow>> run_bench(std::span<const BenchScene> scenes,
                                        std::span<const std::string> strategies,
                                        const StrategyFactory& factory, const BenchConfig& config,
                                        const BenchProgress& progress) {
  if (auto valid = validate(scenes, strategies, config); !valid) return valid.error();
  std::vector<BenchRow> rows;
  for (const BenchScene& scene : scenes) {
    // Made once per scene, so precomputed trees serve every size and repetition; released
    // before the next scene's are made.
    std::vector<MadeStrategy> made;
    for (const std::string& name : strategies)
      made.push_back(make_timed(factory, name, *scene.animation));
    for (const BenchSize& size : config.sizes)
      if (auto ran = run_size(scene, size, strategies, made, config, progress, rows); !ran)
        return ran.error();
  }
  return rows;
}

}  // namespace bihrt
