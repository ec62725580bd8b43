// bihrt bench: the precomputed-BIH post's frames-per-second table (eager, lazy and precomputed
// BIHs on the four animations at 200x200 and 800x800), reproduced with the SAH variant and
// the Embree baselines measured beside them, every frame's hits checked against eager's.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "animation_options.hpp"
#include "bihrt/bench/bench_chart.hpp"
#include "bihrt/bench/bench_report.hpp"
#include "bihrt/bench/bench_runner.hpp"
#include "bihrt/bench/machine_facts.hpp"
#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/io/animation_source.hpp"
#include "bihrt/io/atomic_file.hpp"
#include "bihrt/simd/isa.hpp"
#include "bihrt/strategies.hpp"
#include "cli.hpp"
#include "progress.hpp"
#include "strategy_options.hpp"
#if BIHRT_WITH_EMBREE
#include "bihrt/embree/embree_strategies.hpp"
#endif

namespace bihrt::cli {

namespace {

constexpr int kMaxImageSide = 8192;
// --quick: every row of the full table from one short playback, to see the shape in seconds.
constexpr std::size_t kQuickFramesPerKey = 1;
constexpr std::size_t kQuickMaxFrames = 6;
constexpr std::size_t kQuickReps = 1;

struct BenchCommand {
  std::string scenes = "doll,hand,ben,fairy";
  std::string sizes = "200x200,800x800";
  std::string strategies;  // empty: every strategy but the brute-force reference
  std::size_t reps = 3;
  std::size_t frames_per_key = 4;
  std::size_t max_frames = 0;
  bool quick = false;
  unsigned threads = 0;
  bool shadows = false;
  int ao_samples = 0;
  float shutter = 0.0f;
  int samples = 1;
  std::string camera_path = "fixed";
  bool verbose = false;
  std::string json;
  std::string svg;
  StrategyOptions strategy;
  LoadOptions load;
  // Which options were given, so that --quick does not override them.
  const CLI::Option* reps_option = nullptr;
  const CLI::Option* frames_per_key_option = nullptr;
  const CLI::Option* max_frames_option = nullptr;
};

std::vector<std::string> split_list(const std::string& text, const char* flag) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma - begin);
    if (item.empty())
      throw UserError(std::string(flag) + " '" + text +
                      "': empty item in the comma-separated list");
    items.push_back(item);
    if (comma == std::string::npos) return items;
    begin = comma + 1;
  }
}

BenchSize parse_size(const std::string& item) {
  const auto bad = [&] {
    return UserError("--sizes item '" + item + "': expected WIDTHxHEIGHT, each from 1 to " +
                     std::to_string(kMaxImageSide) + ", e.g. 800x800");
  };
  const std::size_t x = item.find('x');
  if (x == std::string::npos) throw bad();
  const auto side = [&](const std::string& part) {
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos ||
        part.size() > 5)
      throw bad();
    const int value = std::stoi(part);
    if (value < 1 || value > kMaxImageSide) throw bad();
    return value;
  };
  return {side(item.substr(0, x)), side(item.substr(x + 1))};
}

std::vector<std::string> default_strategies() {
  std::vector<std::string> names;
  for (const std::string& name : all_strategy_names())
    if (name != "brute-force") names.push_back(name);
  return names;
}

/// The strategies --strategies names (default: all but brute force); under an open shutter,
/// only those that trace each ray at its own time, and naming another is a mistake.
std::vector<std::string> parse_strategies(const std::string& text, bool motion_blur) {
  if (text.empty() && motion_blur) {
    std::vector<std::string> names = default_strategies();
    std::erase_if(names, [](const std::string& name) { return !traces_own_time(name); });
    return names;
  }
  if (text.empty()) return default_strategies();
  const std::vector<std::string> known = all_strategy_names();
  std::vector<std::string> names = split_list(text, "--strategies");
  for (const std::string& name : names) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw UserError("--strategies item '" + name + "': unknown strategy (known: " + list + ")");
    }
    if (std::count(names.begin(), names.end(), name) > 1)
      throw UserError("--strategies item '" + name + "' is listed twice");
    if (motion_blur && !traces_own_time(name))
      throw UserError("--strategies item '" + name +
                      "' traces every ray at the frame's time: with --shutter, choose among "
                      "those that trace each ray at its own (" +
                      own_time_strategy_names() + ")");
  }
  return names;
}

/// A bare built-in name ("doll") means builtin:doll; anything else is an animation spec.
std::string scene_spec(const std::string& item) {
  return find_builtin_animation(item) != nullptr ? "builtin:" + item : item;
}

/// Loads every scene before anything is timed, so that a bad file fails at once.
std::vector<LoadedAnimation> load_scenes(const std::vector<std::string>& items,
                                         const LoadOptions& options) {
  std::vector<LoadedAnimation> loaded;
  for (const std::string& item : items) {
    LoadedAnimation scene = take(load_animation(scene_spec(item), options));
    // Tables and charts key rows by label: two scenes must not share one.
    const std::string base = scene.label;
    for (int n = 2;
         std::any_of(loaded.begin(), loaded.end(),
                     [&](const LoadedAnimation& other) { return other.label == scene.label; });
         ++n)
      scene.label = base + " (" + std::to_string(n) + ")";
    loaded.push_back(std::move(scene));
  }
  return loaded;
}

BenchConfig make_config(const BenchCommand& command) {
  BenchConfig config;
  config.sizes.clear();
  for (const std::string& item : split_list(command.sizes, "--sizes"))
    config.sizes.push_back(parse_size(item));
  config.reps = command.reps;
  config.frames_per_key = command.frames_per_key;
  config.max_frames = command.max_frames;
  if (command.quick) {
    if (command.reps_option->count() == 0) config.reps = kQuickReps;
    if (command.frames_per_key_option->count() == 0) config.frames_per_key = kQuickFramesPerKey;
    if (command.max_frames_option->count() == 0) config.max_frames = kQuickMaxFrames;
  }
  if (config.reps < 1) throw UserError("--reps must be at least 1");
  if (config.frames_per_key < 1) throw UserError("--frames-per-key must be at least 1");
  if (command.ao_samples < 0) throw UserError("--ao must not be negative");
  check_motion_blur_options(command.shutter, command.samples);
  config.render.shadows = command.shadows;
  config.render.ao_samples = command.ao_samples;
  config.render.threads = command.threads;
  config.render.shutter = command.shutter;
  config.render.samples = command.samples;
  if (command.camera_path == "fly")
    config.camera_path = CameraPath::kFly;
  else if (command.camera_path != "fixed")
    throw UserError("--camera-path '" + command.camera_path + "': expected fixed or fly");
  return config;
}

StrategyFactory make_factory(const BihConfig& bih) {
  return [bih](std::string_view name,
               const Animation& animation) -> Result<std::unique_ptr<Strategy>> {
    try {
      return make_any_strategy(std::string(name), animation, bih);
    } catch (const UserError& error) {
      return Error{error.what()};
    }
  };
}

std::string shading_text(const BenchConfig& config) {
  std::string text = "headlight";
  if (config.render.shadows) text += ", shadows";
  if (config.render.ao_samples > 0)
    text += ", ambient occlusion " + std::to_string(config.render.ao_samples) + " rays/pixel";
  if (config.render.shutter > 0.0f) {
    char blur[96];
    std::snprintf(blur, sizeof blur, "; motion blur: shutter %g keyframes, %d rays/pixel",
                  double(config.render.shutter), config.render.samples);
    text += blur;
  }
  return text;
}

std::string counted(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string header(const BenchConfig& config, const std::vector<BenchScene>& scenes,
                   const std::vector<std::string>& strategies) {
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const unsigned used = config.render.threads > 0 ? config.render.threads : hardware;
  std::string text = "# bihrt bench\n\n";
  text += "- Machine: " + cpu_model() + ", " + std::to_string(used) + " of " +
          std::to_string(hardware) + " hardware threads; bihrt compiled for " + compiled_isa() +
          "\n";
  text += "- Ray kernels: " + std::string(isa_name(active_isa())) + " (" +
          std::to_string(packet_width(active_isa())) +
          "-lane packets; chosen at run time from this CPU, BIHRT_ISA=scalar|avx2|avx512 forces "
          "one)\n";
#if BIHRT_WITH_EMBREE
  text += "- Embree: " + embree_description() + "\n";
#else
  text += "- Embree: not built in (configure with BIHRT_WITH_EMBREE=ON)\n";
#endif
  text += "- Scenes:";
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const Animation& animation = *scenes[i].animation;
    text += (i == 0 ? " " : "; ") + scenes[i].label + " " +
            std::to_string(animation.triangle_count()) + " triangles, " +
            std::to_string(animation.keyframe_count()) + " keyframes, " +
            std::to_string(bench_frame_times(animation, config).size()) + " frames";
  }
  text += "\n- Playback: " + counted(config.frames_per_key, "frame") +
          " per keyframe interval over T in [0, K-1]";
  if (config.max_frames > 0) text += ", at most " + std::to_string(config.max_frames);
  if (config.camera_path == CameraPath::kFly) {
    char fly[160];
    std::snprintf(fly, sizeof fly,
                  "; the camera flies in from %g to %g times the framing distance meanwhile",
                  double(kFlyFarthest), double(kFlyNearest));
    text += fly;
  }
  text += "; fps = frames / (prepare + trace + shade), median of " +
          counted(config.reps, "playback") +
          "; one-time setup (precomputed trees, Embree motion scenes) excluded, see "
          "setup ms. Shading: " +
          shading_text(config) + ".\n";
  const bool has_reference =
      std::find(strategies.begin(), strategies.end(), config.check.reference) != strategies.end();
  const std::string reference = has_reference ? config.check.reference : strategies.front();
  // The exact rule applies between the reference and the benchmarked strategies it lists.
  std::string exact;
  const bool reference_exact = std::find(config.check.exact.begin(), config.check.exact.end(),
                                         reference) != config.check.exact.end();
  for (const std::string& name : strategies)
    if (reference_exact && name != reference &&
        std::find(config.check.exact.begin(), config.check.exact.end(), name) !=
            config.check.exact.end())
      exact += (exact.empty() ? "" : ", ") + name;
  text += "- Check: every frame's primary hits against " + reference + "'s, pixel by pixel; ";
  if (!exact.empty()) text += exact + " must match them exactly, ";
  text += "the others may differ in at most max(" + std::to_string(config.check.min_pixels) + ", " +
          format_fps(config.check.fraction * 100.0) + "% of the pixels) per frame.\n";
  return text;
}

/// Fails at once if `path` cannot be written, rather than after a run of minutes. The probe's
/// temporary file is removed again, so an interrupted run leaves nothing behind.
void check_writable(const std::string& path) {
  if (path.empty()) return;
  AtomicFile probe(path);
  take(probe.open());
}

void write_output(const std::string& path, const std::string& text) {
  if (!path.empty()) take(write_file_atomically(path, text));
}

/// --verbose: what each deciding strategy (auto) chose in every frame of its first playback.
void print_frame_notes(const std::vector<BenchRow>& rows) {
  for (const BenchRow& row : rows) {
    if (row.frame_notes.empty()) continue;
    std::printf("\n## %s %dx%d, %s: each frame's choice\n\n", row.scene.c_str(), row.width,
                row.height, row.strategy.c_str());
    for (std::size_t frame = 0; frame < row.frame_notes.size(); ++frame)
      std::printf("- frame %zu: %s\n", frame, row.frame_notes[frame].c_str());
  }
}

void run_bench_command(const BenchCommand& command) {
  // Everything that does not need the scenes is checked before loading them.
  const BenchConfig config = make_config(command);
  const std::vector<std::string> strategies =
      parse_strategies(command.strategies, config.render.shutter > 0.0f);
  const std::vector<std::string> items = split_list(command.scenes, "--scenes");
  check_writable(command.json);
  check_writable(command.svg);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<LoadedAnimation> loaded = load_scenes(items, command.load);
  std::vector<BenchScene> scenes;
  for (const LoadedAnimation& scene : loaded)
    scenes.push_back({scene.label, &scene.animation, scene.view_distance});

  std::vector<BenchRow> rows;
  {
    ProgressBar progress(bench_total_frames(scenes, strategies.size(), config), "bench");
    rows = take(run_bench(scenes, strategies, make_factory(command.strategy.bih), config,
                          [&progress] { progress.advance(); }));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string text = header(config, scenes, strategies) + "\n## Frames per second\n\n" +
                           bench_fps_table(rows) + "\n## Per frame\n\n" + bench_detail_table(rows);
  std::printf("%s\nTotal %.1f s, loading and setup included.\n", text.c_str(), seconds);
  if (command.verbose) print_frame_notes(rows);
  std::fflush(stdout);
  write_output(command.json, bench_json(rows));
  write_output(command.svg, bench_svg(rows, "bihrt bench: frames per second, " + cpu_model()));

  std::size_t failed = 0;
  std::string first;
  for (const BenchRow& row : rows) {
    if (row.checksum_ok) continue;
    if (failed++ == 0)
      first = row.scene + " " + std::to_string(row.width) + "x" + std::to_string(row.height) + " " +
              row.strategy + ": " + row.failure;
  }
  if (failed > 0) {
    // The tables and files above hold every row, the failed ones flagged; the exit code says
    // that the numbers are not to be trusted.
    std::fprintf(stderr, "bihrt: error: %zu of %zu rows failed the hit check; first: %s\n", failed,
                 rows.size(), first.c_str());
    std::exit(1);
  }
}

void add_bench(CLI::App& app) {
  auto command = std::make_shared<BenchCommand>();
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Frames per second of whole animation playbacks, the table of the precomputed-BIH post: "
      "every scene x size x strategy plays the animation at the same frame times, each frame "
      "costing prepare (rebuild, reset or nothing) + trace + shade; one-time setup is reported "
      "apart. Every frame's hits are checked against eager's. Prints a Markdown table of fps "
      "and one of per-frame details; exit code 1 if any check failed.");
  bench
      ->add_option("--scenes", command->scenes,
                   "Comma-separated animations: built-in names (doll, hand, ben, fairy) or any "
                   "ANIM spec. " +
                       std::string(kAnimationHelp))
      ->capture_default_str();
  add_load_options(*bench, command->load);
  bench->add_option("--sizes", command->sizes, "Comma-separated image sizes WIDTHxHEIGHT")
      ->capture_default_str();
  bench->add_option(
      "--strategies", command->strategies,
      "Comma-separated strategies (default: all but brute-force): " + join_names(strategy_names())
#if BIHRT_WITH_EMBREE
          + ", " + join_names(embree_strategy_names())
#endif
  );
  command->reps_option =
      bench
          ->add_option("--reps", command->reps,
                       "Playbacks per configuration; the median counts. The strategies' playbacks "
                       "alternate (the first of each, then the second of each), so that a host "
                       "whose speed drifts slows every column alike")
          ->capture_default_str();
  command->frames_per_key_option =
      bench
          ->add_option("--frames-per-key", command->frames_per_key,
                       "Frames per keyframe interval: F (K-1) + 1 frames at T = i / F")
          ->capture_default_str();
  command->max_frames_option =
      bench->add_option("--max-frames", command->max_frames,
                        "If > 0, play at most this many frames, spread evenly over [0, K-1]");
  bench->add_flag("--quick", command->quick,
                  "Every row of the table from one short playback: 1 frame per keyframe "
                  "interval, at most " +
                      std::to_string(kQuickMaxFrames) +
                      " frames, 1 repetition (explicit "
                      "--reps, --frames-per-key, --max-frames win)");
  bench->add_option("--threads", command->threads,
                    "Rendering threads; 0 (default) uses every hardware thread");
  bench->add_flag("--shadows", command->shadows, "Trace one shadow ray per lit pixel");
  bench->add_option("--ao", command->ao_samples,
                    "Ambient occlusion with N rays per hit pixel; 0 (default) is off");
  bench
      ->add_option("--shutter", command->shutter,
                   "Motion blur: every frame's rays see the mesh at times of their own in a "
                   "shutter this long (keyframes) around the frame's time; only the strategies "
                   "that trace each ray at its own time take part (precomputed, "
                   "precomputed-sah, embree-motion). 0 (default): no blur")
      ->capture_default_str();
  bench->add_option("--spp", command->samples, "Rays per pixel under an open --shutter")
      ->capture_default_str();
  char fly_help[256];
  std::snprintf(fly_help, sizeof fly_help,
                "fixed: the framed view in every frame; fly: the camera flies in while the "
                "animation plays, from %g times the framing distance (the mesh a few pixels "
                "wide) to %g (filling the frame), so that the best strategy changes on the way",
                double(kFlyFarthest), double(kFlyNearest));
  bench->add_option("--camera-path", command->camera_path, fly_help)->capture_default_str();
  bench->add_flag("--verbose", command->verbose,
                  "After the tables, print what auto chose in each frame and why (the predicted "
                  "ms of each strategy it weighs)");
  bench->add_option("--json", command->json, "Also write the rows as a JSON array to this file");
  bench->add_option("--svg", command->svg, "Also draw the fps as an SVG bar chart to this file");
  add_strategy_options(*bench, command->strategy, /*with_strategy=*/false);
  bench->callback([command] { run_bench_command(*command); });
}

const CommandRegistration registration(60, add_bench);

}  // namespace

}  // namespace bihrt::cli
