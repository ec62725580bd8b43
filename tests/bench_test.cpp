// Tests of the frame-loop benchmark: the runner on a tiny scene (rows, checks against an
// independent brute-force render, failures reported as rows), its writers, and `bihrt bench
// --quick` end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bihrt/bench/bench_chart.hpp"
#include "bihrt/bench/bench_report.hpp"
#include "bihrt/bench/bench_runner.hpp"
#include "bihrt/brute_force.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/strategies.hpp"
#include "cli_runner.hpp"
#include "temp_dir.hpp"
#include "test_scenes.hpp"
#if BIHRT_WITH_EMBREE
#include "bihrt/embree/embree_strategies.hpp"
#endif

namespace bihrt {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 32;

// Finds nothing: the "deliberately wrong strategy" whose rows must fail.
class MissEverything final : public Strategy {
 public:
  std::string_view name() const override { return "miss-all"; }
  void prepare(float) override {}
  Hit intersect(const Ray&) const override { return {}; }
  bool occluded(const Ray&) const override { return false; }
};

// Eager, except that the primary ray of one pixel misses: one pixel differs per frame.
class DropOnePixel final : public Strategy {
 public:
  DropOnePixel(std::unique_ptr<Strategy> inner, Vec3 dropped_direction)
      : inner_(std::move(inner)), dropped_(dropped_direction) {}
  std::string_view name() const override { return "drop-one"; }
  void prepare(float time) override { inner_->prepare(time); }
  Hit intersect(const Ray& ray) const override {
    if (ray.direction.x == dropped_.x && ray.direction.y == dropped_.y &&
        ray.direction.z == dropped_.z)
      return {};
    return inner_->intersect(ray);
  }
  bool occluded(const Ray& ray) const override { return inner_->occluded(ray); }

 private:
  std::unique_ptr<Strategy> inner_;
  Vec3 dropped_;
};

// Eager for the first `good_frames` prepare() calls, then it misses everything: the same
// hits as the reference in the first playback, other ones in the second.
class ForgetsLater final : public Strategy {
 public:
  ForgetsLater(std::unique_ptr<Strategy> inner, int good_frames)
      : inner_(std::move(inner)), good_frames_(good_frames) {}
  std::string_view name() const override { return "forgets"; }
  void prepare(float time) override {
    inner_->prepare(time);
    ++prepared_;
  }
  Hit intersect(const Ray& ray) const override {
    return prepared_ <= good_frames_ ? inner_->intersect(ray) : Hit{};
  }
  bool occluded(const Ray& ray) const override { return inner_->occluded(ray); }

 private:
  std::unique_ptr<Strategy> inner_;
  int good_frames_;
  int prepared_ = 0;
};

// The names of the strategies whose prepare() was called, in order, by Logged.
std::vector<std::string>& prepare_log() {
  static std::vector<std::string> log;
  return log;
}

// Eager under another name, which notes every prepare() in prepare_log().
class Logged final : public Strategy {
 public:
  Logged(std::unique_ptr<Strategy> inner, std::string name)
      : inner_(std::move(inner)), name_(std::move(name)) {}
  std::string_view name() const override { return name_; }
  void prepare(float time) override {
    prepare_log().push_back(name_);
    inner_->prepare(time);
  }
  Hit intersect(const Ray& ray) const override { return inner_->intersect(ray); }
  bool occluded(const Ray& ray) const override { return inner_->occluded(ray); }

 private:
  std::unique_ptr<Strategy> inner_;
  std::string name_;
};

CameraSpec bench_camera(const Animation& animation, const BenchScene& scene) {
  return frame_bounds(animation.union_bounds(), 1.0f, scene.view_distance);
}

// The factory of these tests: the real strategies by name, plus the test-only ones.
StrategyFactory test_factory(const BenchScene& scene, const BenchConfig& config) {
  return [scene, config](std::string_view name,
                         const Animation& animation) -> Result<std::unique_ptr<Strategy>> {
    if (name == "miss-all") return std::unique_ptr<Strategy>(std::make_unique<MissEverything>());
    if (name == "forgets") {
      auto eager = make_strategy("eager", animation);
      if (!eager) return eager.error();
      const int playback = int(bench_frame_times(animation, config).size());
      // The warm-up frame and the first playback see eager's hits.
      return std::unique_ptr<Strategy>(
          std::make_unique<ForgetsLater>(std::move(eager).value(), playback + 1));
    }
    if (name.starts_with("logged-")) {
      auto eager = make_strategy("eager", animation);
      if (!eager) return eager.error();
      return std::unique_ptr<Strategy>(
          std::make_unique<Logged>(std::move(eager).value(), std::string(name)));
    }
    if (name == "drop-one") {
      auto eager = make_strategy("eager", animation);
      if (!eager) return eager.error();
      auto camera = PinholeCamera::create(bench_camera(animation, scene), kSide, kSide);
      if (!camera) return camera.error();
      const Vec3 centre = camera->primary_ray(kSide / 2, kSide / 2, 0.0f).direction;
      return std::unique_ptr<Strategy>(
          std::make_unique<DropOnePixel>(std::move(eager).value(), centre));
    }
#if BIHRT_WITH_EMBREE
    if (engine_of(name) == "embree") return make_embree_strategy(name, animation);
#endif
    return make_strategy(name, animation);
  };
}

struct TinyBench {
  Animation animation;
  BenchScene scene;
  BenchConfig config;

  explicit TinyBench(Animation made) : animation(std::move(made)) {
    scene = {"tiny", &animation, 1.0f};
    config.sizes = {{kSide, kSide}};
    config.frames_per_key = 2;
    config.reps = 2;
    config.render.threads = 2;
  }

  std::vector<BenchRow> run(const std::vector<std::string>& strategies) const {
    auto rows = run_bench(std::span(&scene, 1), strategies, test_factory(scene, config), config);
    EXPECT_TRUE(rows) << rows.error().message;
    return rows ? std::move(rows).value() : std::vector<BenchRow>{};
  }
};

// Moving random triangles: no two share an edge, so no ray meets two at the same distance and
// every correct strategy hits exactly the brute force's triangles.
Animation moving_soup() {
  return test::make_triangle_soup(300, 3, 0.2f, 7);
}

const BenchRow& row_of(const std::vector<BenchRow>& rows, const std::string& strategy) {
  const auto found = std::find_if(rows.begin(), rows.end(),
                                  [&](const BenchRow& row) { return row.strategy == strategy; });
  EXPECT_NE(found, rows.end()) << strategy;
  return *found;
}

// The checksum and hit count of one playback, rendered here without the renderer: every
// pixel's ray against every triangle of the mesh blended to the frame's time.
struct Reference {
  std::uint64_t checksum = 0;
  std::uint64_t hits = 0;
};

Reference brute_force_playback(const TinyBench& bench) {
  const Animation& animation = bench.animation;
  std::vector<Vec3> positions(animation.vertex_count());
  Reference reference;
  const std::vector<float> times = bench_frame_times(animation, bench.config);
  for (std::size_t frame = 0; frame < times.size(); ++frame) {
    const float time = times[frame];
    // The fly-through's camera worked out here, from its two ends.
    CameraSpec spec = bench_camera(animation, bench.scene);
    if (bench.config.camera_path == CameraPath::kFly) {
      const float along = float(frame) / float(times.size() - 1);
      const float distance = kFlyFarthest * std::pow(kFlyNearest / kFlyFarthest, along);
      spec.eye = spec.look_at + (spec.eye - spec.look_at) * distance;
    }
    auto camera = PinholeCamera::create(spec, kSide, kSide);
    EXPECT_TRUE(camera);
    animation.blend_positions(time, positions);
    std::vector<std::uint32_t> prims;
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x) {
        const Hit hit =
            intersect_brute_force(animation.faces(), positions, camera->primary_ray(x, y, time));
        prims.push_back(hit.prim);
        reference.hits += hit.found();
      }
    reference.checksum += prim_checksum(prims);
  }
  return reference;
}

std::vector<std::string> tiny_strategies() {
  std::vector<std::string> names = {"eager", "lazy", "precomputed"};
#if BIHRT_WITH_EMBREE
  names.push_back("embree-refit");
#endif
  return names;
}

TEST(BenchFrameTimes, FramesPerKeyIntervalOverTheWholeAnimation) {
  const Animation three = test::make_cube(3, {0.1f, 0.0f, 0.0f});
  BenchConfig config;
  config.frames_per_key = 4;
  EXPECT_EQ(bench_frame_times(three, config),
            (std::vector<float>{0.0f, 0.25f, 0.5f, 0.75f, 1.0f, 1.25f, 1.5f, 1.75f, 2.0f}));
  config.max_frames = 3;
  EXPECT_EQ(bench_frame_times(three, config), (std::vector<float>{0.0f, 1.0f, 2.0f}));
  config.max_frames = 9;  // not more than the cap: all of them
  EXPECT_EQ(bench_frame_times(three, config).size(), 9u);
  EXPECT_EQ(bench_frame_times(test::make_cube(1), config), std::vector<float>{0.0f});
}

TEST(BenchRunner, EveryRowIsMeasuredAndMatchesAnIndependentBruteForceRender) {
  const TinyBench bench(moving_soup());
  const std::vector<std::string> strategies = tiny_strategies();
  const auto before = std::chrono::steady_clock::now();
  const std::vector<BenchRow> rows = bench.run(strategies);
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before).count();
  ASSERT_EQ(rows.size(), strategies.size());
  const Reference reference = brute_force_playback(bench);
  ASSERT_GT(reference.hits, 0u);
  ASSERT_LT(reference.hits, 5u * kSide * kSide);  // some pixels miss: misses are checked too
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const BenchRow& row = rows[i];
    SCOPED_TRACE(row.strategy);
    EXPECT_EQ(row.strategy, strategies[i]);
    EXPECT_EQ(row.scene, "tiny");
    EXPECT_EQ(row.width, kSide);
    EXPECT_EQ(row.frames, 5u);
    EXPECT_EQ(row.reps, 2u);
    EXPECT_EQ(row.engine, engine_of(row.strategy));
    EXPECT_TRUE(row.checksum_ok) << row.failure;
    EXPECT_EQ(row.checksum, reference.checksum);
    EXPECT_EQ(row.primary_hits, reference.hits);
    EXPECT_GT(row.fps, 0.0);
    EXPECT_GT(row.mrays_per_s, 0.0);
    // fps counts the whole frame, so it cannot exceed what its parts allow.
    EXPECT_LE(row.fps, 1000.0 / (row.build_ms + row.trace_ms + row.shade_ms) * 1.0001);
  }
  EXPECT_EQ(row_of(rows, "eager").checksum, row_of(rows, "lazy").checksum);
  EXPECT_DOUBLE_EQ(row_of(rows, "eager").sorted_fraction, 1.0);
  EXPECT_LE(row_of(rows, "lazy").sorted_fraction, 1.0);
  // Making the keyframe-pair trees is measured, and is part of the run.
  EXPECT_GT(row_of(rows, "precomputed").setup_ms, 0.0);
  EXPECT_LE(row_of(rows, "precomputed").setup_ms, run_ms);
}

TEST(BenchRunner, AFlyThroughMovesTheCameraEveryFrameAndAutoSaysWhatItChose) {
  TinyBench bench(moving_soup());
  bench.config.camera_path = CameraPath::kFly;
  bench.config.frames_per_key = 4;
  const std::vector<BenchRow> rows = bench.run({"eager", "lazy", "precomputed-sah", "auto"});
  const Reference reference = brute_force_playback(bench);
  // From afar the soup covers a few pixels, close up it overfills the image.
  ASSERT_GT(reference.hits, 0u);
  for (const BenchRow& row : rows) {
    SCOPED_TRACE(row.strategy);
    EXPECT_TRUE(row.checksum_ok) << row.failure;
    EXPECT_EQ(row.checksum, reference.checksum);
    EXPECT_EQ(row.primary_hits, reference.hits);
    EXPECT_EQ(row.frame_notes.size(), row.strategy == "auto" ? row.frames : 0u);
  }
  for (const std::string& note : row_of(rows, "auto").frame_notes)
    EXPECT_NE(note.find("predicted ms:"), std::string::npos) << note;
  TinyBench fixed(moving_soup());
  fixed.config.frames_per_key = 4;
  EXPECT_NE(brute_force_playback(fixed).checksum, reference.checksum) << "the camera moved";
}

TEST(BenchRunner, AWrongStrategyIsAFailedRowNotAHiddenOne) {
  const TinyBench bench(moving_soup());
  const std::vector<BenchRow> rows = bench.run({"eager", "miss-all", "lazy", "no-such-strategy"});
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_TRUE(row_of(rows, "eager").checksum_ok);
  EXPECT_TRUE(row_of(rows, "lazy").checksum_ok);
  const BenchRow& miss = row_of(rows, "miss-all");
  EXPECT_FALSE(miss.checksum_ok);
  EXPECT_EQ(miss.primary_hits, 0u);
  EXPECT_NE(miss.failure.find("frame 0"), std::string::npos) << miss.failure;
  EXPECT_NE(miss.failure.find("eager"), std::string::npos) << miss.failure;
  const BenchRow& unknown = row_of(rows, "no-such-strategy");
  EXPECT_FALSE(unknown.checksum_ok);
  EXPECT_NE(unknown.failure.find("no-such-strategy"), std::string::npos) << unknown.failure;

  // Every writer shows the failure.
  EXPECT_NE(bench_fps_table(rows).find("FAIL"), std::string::npos);
  EXPECT_NE(bench_detail_table(rows).find("FAIL: frame 0"), std::string::npos);
  const nlohmann::json json = nlohmann::json::parse(bench_json(rows));
  ASSERT_EQ(json.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(json[i].at("strategy").get<std::string>(), rows[i].strategy);
    EXPECT_EQ(json[i].at("checksum_ok").get<bool>(), rows[i].checksum_ok);
    EXPECT_EQ(json[i].at("failure").is_null(), rows[i].checksum_ok);
  }
}

TEST(BenchRunner, ALaterRepetitionThatHitsOtherwiseFails) {
  const TinyBench bench(moving_soup());
  const std::vector<BenchRow> rows = bench.run({"eager", "forgets"});
  const BenchRow& forgets = row_of(rows, "forgets");
  EXPECT_FALSE(forgets.checksum_ok);
  EXPECT_NE(forgets.failure.find("repetition 2"), std::string::npos) << forgets.failure;
}

TEST(BenchRunner, TheStrategiesPlaybacksAlternateEachAfterAnUntimedFrame) {
  TinyBench bench(moving_soup());
  bench.config.reps = 3;
  prepare_log().clear();
  const std::vector<BenchRow> rows = bench.run({"logged-a", "logged-b"});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[1].checksum_ok) << rows[1].failure;
  const std::size_t frames = bench_frame_times(bench.animation, bench.config).size();
  std::vector<std::string> expected;
  for (std::size_t rep = 0; rep < bench.config.reps; ++rep)
    for (const char* name : {"logged-a", "logged-b"})
      expected.insert(expected.end(), frames + 1, name);
  EXPECT_EQ(prepare_log(), expected);
}

TEST(BenchRunner, OnePixelOffPassesTheToleranceButNotTheExactCheck) {
  // A sphere fills the centre pixel in every frame.
  TinyBench bench(test::make_sphere(12, 24, 1.0f, 2));
  std::vector<BenchRow> rows = bench.run({"eager", "drop-one"});
  EXPECT_TRUE(row_of(rows, "drop-one").checksum_ok) << row_of(rows, "drop-one").failure;
  EXPECT_EQ(row_of(rows, "drop-one").max_pixels_differing, 1u);
  EXPECT_EQ(row_of(rows, "drop-one").max_hits_differing, 1u);
  EXPECT_NE(row_of(rows, "drop-one").checksum, row_of(rows, "eager").checksum);

  bench.config.check.exact.push_back("drop-one");  // as if it had to build eager's tree
  rows = bench.run({"eager", "drop-one"});
  EXPECT_FALSE(row_of(rows, "drop-one").checksum_ok);
  EXPECT_NE(row_of(rows, "drop-one").failure.find("must equal"), std::string::npos);

  bench.config.check = {};
  bench.config.check.min_pixels = 0;
  bench.config.check.fraction = 0.0;
  rows = bench.run({"eager", "drop-one"});
  EXPECT_FALSE(row_of(rows, "drop-one").checksum_ok);
  EXPECT_NE(row_of(rows, "drop-one").failure.find("1 pixels"), std::string::npos);
}

TEST(BenchRunner, WithoutEagerTheFirstStrategyIsTheReference) {
  const TinyBench bench(moving_soup());
  const std::vector<BenchRow> rows = bench.run({"lazy", "miss-all"});
  EXPECT_TRUE(row_of(rows, "lazy").checksum_ok);
  EXPECT_FALSE(row_of(rows, "miss-all").checksum_ok);
  EXPECT_NE(row_of(rows, "miss-all").failure.find("lazy"), std::string::npos);
}

TEST(BenchRunner, RejectsWhatItCannotRun) {
  const TinyBench bench(moving_soup());
  const std::vector<std::string> eager = {"eager"};
  const auto factory = test_factory(bench.scene, bench.config);
  EXPECT_FALSE(run_bench({}, eager, factory, bench.config));
  EXPECT_FALSE(run_bench(std::span(&bench.scene, 1), {}, factory, bench.config));
  BenchConfig no_reps = bench.config;
  no_reps.reps = 0;
  EXPECT_FALSE(run_bench(std::span(&bench.scene, 1), eager, factory, no_reps));
  BenchConfig zero_size = bench.config;
  zero_size.sizes = {{0, 16}};
  EXPECT_FALSE(run_bench(std::span(&bench.scene, 1), eager, factory, zero_size));
}

TEST(BenchReport, TablesAndChartHaveOneEntryPerRow) {
  // Two scenes and two sizes, so the grid is not trivially one cell wide.
  const Animation soup = moving_soup();
  const Animation sphere = test::make_sphere(8, 16, 1.0f, 2);
  const std::vector<BenchScene> scenes = {{"soup", &soup, 1.0f}, {"sphere", &sphere, 1.0f}};
  BenchConfig config;
  config.sizes = {{kSide, kSide}, {24, 16}};
  config.frames_per_key = 1;
  config.reps = 1;
  config.render.threads = 2;
  const std::vector<std::string> strategies = tiny_strategies();
  std::size_t progress_calls = 0;
  auto rows = run_bench(scenes, strategies, test_factory(scenes[0], config), config,
                        [&] { ++progress_calls; });
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 2u * 2u * strategies.size());
  EXPECT_EQ(progress_calls, bench_total_frames(scenes, strategies.size(), config));
  for (const BenchRow& row : *rows) EXPECT_TRUE(row.checksum_ok) << row.failure;

  const std::string table = bench_fps_table(*rows);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 2 + 2);  // header, rule, 2 scenes
  EXPECT_NE(table.find("| soup |"), std::string::npos);
  EXPECT_NE(table.find("24x16: eager"), std::string::npos);
  const std::string detail = bench_detail_table(*rows);
  EXPECT_EQ(std::size_t(std::count(detail.begin(), detail.end(), '\n')), 2 + rows->size());

  const std::string svg = bench_svg(*rows, "test <chart> & co");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  std::size_t bars = 0;
  for (std::size_t at = svg.find("<rect class=\"bar\""); at != std::string::npos;
       at = svg.find("<rect class=\"bar\"", at + 1))
    ++bars;
  EXPECT_EQ(bars, rows->size());
  EXPECT_EQ(svg.find("<chart>"), std::string::npos);  // escaped
  const auto count = [&](const std::string& tag) {
    std::size_t n = 0;
    for (std::size_t at = svg.find(tag); at != std::string::npos; at = svg.find(tag, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<text"), count("</text>"));
  EXPECT_EQ(count("<title>"), count("</title>"));
}

// ---- the command line ----------------------------------------------------------------------

using test::CliRun;
using test::expect_user_error;
using test::read_text;
using test::run_cli;

TEST(BenchCli, QuickRunsEveryRowOfTheTableAndEveryCheckPasses) {
  const test::TempDir dir;
  const fs::path json_path = dir.path() / "bench.json";
  const fs::path svg_path = dir.path() / "bench.svg";
  const CliRun run =
      run_cli(dir, {"bench", "--quick", "--json", json_path.string(), "--svg", svg_path.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const nlohmann::json rows = nlohmann::json::parse(read_text(json_path));
  std::size_t strategies = 0;
  for (std::string_view name : strategy_names()) strategies += name != "brute-force";
#if BIHRT_WITH_EMBREE
  strategies += embree_strategy_names().size();
#endif
  ASSERT_EQ(rows.size(), 4u * 2u * strategies);
  std::set<std::string> scenes, sizes, names;
  for (const nlohmann::json& row : rows) {
    scenes.insert(row.at("scene").get<std::string>());
    sizes.insert(std::to_string(row.at("width").get<int>()) + "x" +
                 std::to_string(row.at("height").get<int>()));
    names.insert(row.at("strategy").get<std::string>());
    EXPECT_TRUE(row.at("checksum_ok").get<bool>()) << row.dump();
    EXPECT_GT(row.at("fps").get<double>(), 0.0);
    EXPECT_EQ(row.at("reps").get<int>(), 1);
  }
  EXPECT_EQ(scenes, (std::set<std::string>{"doll", "hand", "ben", "fairy"}));
  EXPECT_EQ(sizes, (std::set<std::string>{"200x200", "800x800"}));
  EXPECT_EQ(names.size(), strategies);
  EXPECT_NE(run.out.find("| doll |"), std::string::npos);
  EXPECT_EQ(read_text(svg_path).rfind("<svg", 0), 0u);
}

#if BIHRT_WITH_EMBREE
// A row that fails its hit check makes the run fail (exit code 1), with the rows still written.
// Two copies of one quad make every pixel a tie: bihrt gives it to the lower index, as its
// strategies must; Embree resolves it its own way, far beyond the tolerance it is allowed.
TEST(BenchCli, AFailedHitCheckFailsTheRunWithExitCodeOne) {
  const test::TempDir dir;
  const fs::path quads = dir.write("twice.obj",
                                   "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                   "f 1 2 3\nf 1 3 4\nf 1 2 3\nf 1 3 4\n");
  const fs::path json_path = dir.path() / "bench.json";
  const CliRun run =
      run_cli(dir, {"bench", "--scenes", quads.string(), "--sizes", "64x64", "--strategies",
                    "eager,embree-rebuild", "--reps", "1", "--json", json_path.string()});
  EXPECT_EQ(run.exit_code, 1) << run.err << run.out;
  EXPECT_NE(run.out.find("FAIL"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("failed the hit check"), std::string::npos) << run.err;
  const nlohmann::json rows = nlohmann::json::parse(read_text(json_path));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[0].at("checksum_ok").get<bool>()) << rows[0].dump();
  EXPECT_FALSE(rows[1].at("checksum_ok").get<bool>()) << rows[1].dump();
}
#endif

TEST(BenchCli, BadListItemsAndScenesAreUserErrorsAndLeaveNoFile) {
  const test::TempDir dir;
  const fs::path json_path = dir.path() / "bench.json";
  const std::string json = json_path.string();
  expect_user_error(run_cli(dir, {"bench", "--strategies", "eager,fastest", "--json", json}),
                    "'fastest': unknown strategy (known: eager, lazy");
  expect_user_error(run_cli(dir, {"bench", "--sizes", "200x200,big", "--json", json}), "'big'");
  expect_user_error(run_cli(dir, {"bench", "--scenes", "doll,,hand", "--json", json}), "empty");
  const std::string missing = (dir.path() / "missing.obj").string();
  expect_user_error(run_cli(dir, {"bench", "--scenes", "doll," + missing, "--json", json}),
                    missing);
  EXPECT_FALSE(fs::exists(json_path));
  // An output that cannot be written fails before anything runs, and leaves nothing behind.
  const fs::path nowhere = dir.path() / "no" / "such" / "dir" / "bench.svg";
  expect_user_error(run_cli(dir, {"bench", "--svg", nowhere.string()}), nowhere.string());
  EXPECT_FALSE(fs::exists(dir.path() / "no"));
  // Under an open shutter only the strategies that see each ray at its own time can run.
  expect_user_error(run_cli(dir, {"bench", "--shutter", "0.5", "--strategies", "precomputed,eager",
                                  "--json", json}),
                    "'eager' traces every ray at the frame's time");
  expect_user_error(run_cli(dir, {"bench", "--shutter", "-1", "--json", json}), "--shutter");
  expect_user_error(run_cli(dir, {"bench", "--spp", "0", "--json", json}), "--spp");
  expect_user_error(run_cli(dir, {"bench", "--camera-path", "sideways", "--json", json}),
                    "--camera-path");
  EXPECT_FALSE(fs::exists(json_path));
}

TEST(BenchCli, AMotionBlurTableComparesTheStrategiesThatTraceOwnTimes) {
  const test::TempDir dir;
  const fs::path json_path = dir.path() / "bench.json";
  const CliRun run = run_cli(dir, {"bench", "--quick", "--scenes", "doll", "--sizes", "48x48",
                                   "--shutter", "0.5", "--spp", "3", "--json", json_path.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("motion blur: shutter 0.5 keyframes, 3 rays/pixel"), std::string::npos)
      << run.out;
  const nlohmann::json rows = nlohmann::json::parse(read_text(json_path));
  std::vector<std::string> names;
  for (const nlohmann::json& row : rows) {
    names.push_back(row.at("strategy").get<std::string>());
    EXPECT_TRUE(row.at("checksum_ok").get<bool>()) << row.dump();
  }
  std::vector<std::string> expected = {"precomputed", "precomputed-sah"};
#if BIHRT_WITH_EMBREE
  expected.push_back("embree-motion");
#endif
  EXPECT_EQ(names, expected);
  // Mrays/s counts every sample's primary ray: three per pixel per frame.
  for (const nlohmann::json& row : rows)
    EXPECT_NEAR(row.at("mrays_per_s").get<double>() * row.at("trace_ms").get<double>() * 1000.0,
                3.0 * 48 * 48, 1.0)
        << row.dump();
}

}  // namespace
}  // namespace bihrt
