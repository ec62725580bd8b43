// The frame-loop benchmark behind `bihrt bench`: the table of the precomputed-BIH post (frames
// per second of eager, lazy and precomputed BIHs on whole animation playbacks at 200x200 and
// 800x800), with any other Strategy, such as the Embree baselines, measured beside them.
//
// A configuration is (scene, image size, strategy). It plays the animation at the same frame
// times for every strategy, F frames per keyframe interval over [0, K-1], and a frame costs
// what it costs in an interactive viewer: prepare(T) (rebuild, reset or nothing) + trace +
// shade. The one-time work of making a strategy (the precomputed trees, Embree's motion
// scenes) is timed apart. Each strategy is made once per scene and serves every size and
// repetition; one Renderer per (scene, size) serves every strategy, so all trace the same rays.
//
// What is timed is also checked (STYLE.md, point 9): every frame's primary hits are compared,
// pixel by pixel, with those of a reference strategy (eager). The BIH strategies must match its
// checksum exactly; the others (Embree, whose triangle test is not ours) may differ where a ray
// meets two triangles at the same distance (shared edges) or grazes a silhouette, within a
// small tolerance stated in BenchCheck.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/result.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

struct BenchSize {
  int width = 0;
  int height = 0;
};

/// An animation to play, loaded by the caller, who keeps it alive during the run.
struct BenchScene {
  std::string label;  ///< "doll", "hand_%02d", ...: the row name in tables
  const Animation* animation = nullptr;
  float view_distance = 1.0f;  ///< camera distance as a multiple of the auto-framing one
};

/// When a strategy's hits count as the reference's.
struct BenchCheck {
  /// The strategy every other one is compared with; when it is not benchmarked, the first
  /// strategy listed is the reference instead.
  std::string reference = "eager";
  /// Strategies whose hits must be the reference's to the bit: their per-frame checksums must
  /// equal the reference's. Every BIH strategy runs the same watertight test on the same
  /// vertices and keeps the lowest triangle index of a tie (triangle_leaf.hpp), so whatever
  /// its tree, it names the same triangle at the same t, u, v in every pixel.
  std::vector<std::string> exact = {"eager",           "lazy", "refit", "precomputed",
                                    "precomputed-sah", "auto"};
  /// For every other strategy (Embree's), per frame: at most max(min_pixels, fraction * pixels)
  /// pixels may hit another triangle than the reference's (or hit where it misses, or miss where it
  /// hits), so the primary hit counts differ by at most as much.
  double fraction = 0.001;
  std::size_t min_pixels = 2;
};

/// How the camera moves during a playback.
enum class CameraPath : std::uint8_t {
  kFixed,  ///< the scene's auto-framed view, every frame
  kFly,    ///< from kFlyFarthest times the framed distance in to kFlyNearest, geometrically
};

/// The fly-through's ends, as multiples of the auto-framing distance: from afar the animation
/// covers a few pixels of a 200x200 image (most rays miss it), close up it overfills the frame.
inline constexpr float kFlyFarthest = 30.0f;
inline constexpr float kFlyNearest = 0.5f;

/// The camera of frame `frame` of `frames` along `path`, for a scene framed as frame_bounds()
/// frames it.
CameraSpec bench_camera(CameraPath path, const BBox& bounds, float aspect, float view_distance,
                        std::size_t frame, std::size_t frames);

struct BenchConfig {
  std::vector<BenchSize> sizes = {{200, 200}, {800, 800}};
  std::size_t frames_per_key = 4;  ///< frames per keyframe interval
  std::size_t max_frames = 0;      ///< if > 0, at most this many frames, spread over [0, K-1]
  std::size_t reps = 3;            ///< playbacks of each configuration; the median is reported
  CameraPath camera_path = CameraPath::kFixed;
  /// Rendering settings (shadows, ambient occlusion, threads); width and height are replaced
  /// by each entry of `sizes`.
  RenderOptions render;
  BenchCheck check;
};

/// The measured and checked figures of one (scene, size, strategy).
struct BenchRow {
  std::string scene;
  int width = 0;
  int height = 0;
  std::string engine;    ///< "bihrt" or "embree"
  std::string strategy;  ///< the name given to the factory
  std::size_t frames = 0;
  std::size_t reps = 0;

  // Of the repetition with the median playback time.
  double fps = 0.0;          ///< frames / (prepare + trace + shade wall time of the playback)
  double build_ms = 0.0;     ///< per frame: prepare(T)
  double trace_ms = 0.0;     ///< per frame: primary rays (for lazy, with the nodes they build)
  double shade_ms = 0.0;     ///< per frame: shading, shadow and occlusion rays
  double mrays_per_s = 0.0;  ///< primary rays per second of trace time, in millions

  /// False when the strategy reports no frame_counters() (Embree): the next two are unknown.
  bool has_counters = false;
  double nodes_built = 0.0;      ///< per frame, from frame_counters()
  double sorted_fraction = 0.0;  ///< per frame, triangles sorted into leaves / all triangles
  /// Per primary ray, traced one at a time (Strategy::count_traversal) on a sample of the
  /// pixels (one in kCountedPixelStride^2) of every frame of the first playback; 0 where the
  /// strategy does not count (Embree).
  double nodes_per_ray = 0.0;
  double triangles_per_ray = 0.0;
  double setup_ms = 0.0;         ///< making the strategy, once per scene
  std::size_t memory_bytes = 0;  ///< the most the strategy held after any frame (0: unknown)

  std::uint64_t checksum = 0;      ///< sum over the frames of FrameStats::checksum
  std::uint64_t primary_hits = 0;  ///< over all frames of one playback
  /// Over the frames: the most pixels whose hit differs from the reference's, and the most
  /// the primary hit count differs from the reference's.
  std::size_t max_pixels_differing = 0;
  std::size_t max_hits_differing = 0;
  bool checksum_ok = false;
  /// Per frame of the first playback, what the strategy decided (Strategy::frame_note()), for
  /// strategies that decide something (auto); else empty.
  std::vector<std::string> frame_notes;
  /// Empty when the row passed its check; otherwise what failed ("frame 3 (T=0.75): ...").
  std::string failure;
};

/// Every kCountedPixelStride-th pixel of every kCountedPixelStride-th row is counted for
/// BenchRow::nodes_per_ray: enough rays for a steady mean, few enough to cost little untimed.
inline constexpr int kCountedPixelStride = 8;

/// Makes the strategy `name` over `animation` (not yet prepared), or says why it cannot.
using StrategyFactory =
    std::function<Result<std::unique_ptr<Strategy>>(std::string_view name, const Animation&)>;

/// Called after every frame played (warm-ups included), for progress display.
using BenchProgress = std::function<void()>;

/// "bihrt" or, for names starting with "embree", "embree".
std::string_view engine_of(std::string_view strategy);

/// The global times of one playback: T = i / frames_per_key for i = 0 .. F (K-1), or, when
/// that is more than max_frames, max_frames times spread evenly over [0, K-1]. A still mesh
/// (K = 1) plays one frame, at T = 0.
std::vector<float> bench_frame_times(const Animation& animation, const BenchConfig& config);

/// Frames run() will play for `scenes` and `strategy_count` strategies, for progress bars.
std::size_t bench_total_frames(std::span<const BenchScene> scenes, std::size_t strategy_count,
                               const BenchConfig& config);

/// Runs every (scene, size, strategy) and returns one row each, in that order (scene-major,
/// strategies in the order given). A strategy the factory cannot make, or whose hits fail the
/// check, is a row with checksum_ok false and a failure message, not an Error. Errors: an
/// empty list, a scene without animation, no sizes or reps, a camera or image size the
/// Renderer rejects.
Result<std::vector<BenchRow>> run_bench(std::span<const BenchScene> scenes,
                                        std::span<const std::string> strategies,
                                        const StrategyFactory& factory, const BenchConfig& config,
                                        const BenchProgress& progress = {});

}  // namespace bihrt
