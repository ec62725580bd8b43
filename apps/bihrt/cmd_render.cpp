// bihrt render ANIM: ray trace one frame, or N frames spread over the whole animation, to PNG
// (and optionally to a video through ffmpeg), with any strategy. Under mpirun the ranks share
// the work (ranks.hpp): the frames, dealt out round-robin, each rank writing its own; or one
// frame's tiles, gathered by rank 0, which writes the image. Either way every output file is
// the one a single process writes, byte for byte.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "animation_options.hpp"
#include "bihrt/io/animation_source.hpp"
#include "bihrt/render/png.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/strategies.hpp"
#include "cli.hpp"
#include "image_size.hpp"
#include "ranks.hpp"
#include "shared_progress.hpp"
#include "strategy_options.hpp"

extern char** environ;

namespace bihrt::cli {

namespace {

constexpr const char* kDefaultImage = "bihrt.png";
constexpr const char* kDefaultFramePattern = "out/frame_%04d.png";

struct RenderCommand {
  std::string animation;
  LoadOptions load;
  StrategyOptions strategy;
  std::string size = "800x800";
  float time = 0.0f;
  std::size_t frames = 0;
  std::string out;
  bool shadows = false;
  int ao_samples = 0;
  std::string eye, look_at, up;
  float fov = CameraSpec{}.fov_degrees;
  std::string video;
  int fps = 24;
  unsigned threads = 0;
  float shutter = 0.0f;
  int samples = 1;
  // Which options were given, for the checks that depend on it.
  const CLI::Option* time_option = nullptr;
  const CLI::Option* frames_option = nullptr;
};

// The --out pattern of the frames with --frames.
std::string frame_pattern(const RenderCommand& command) {
  return command.out.empty() ? kDefaultFramePattern : command.out;
}

Vec3 parse_vec3(const std::string& text, const char* flag) {
  Vec3 v;
  const char* p = text.c_str();
  for (int axis = 0; axis < 3; ++axis) {
    char* end = nullptr;
    v[axis] = std::strtof(p, &end);
    const char expected = axis < 2 ? ',' : '\0';
    if (end == p || *end != expected || !std::isfinite(v[axis]))
      throw UserError(std::string(flag) + " '" + text + "': expected three numbers x,y,z");
    p = end + 1;
  }
  return v;
}

// Frame patterns take exactly one integer conversion, %d or %0Nd (what ffmpeg's image sequence
// reader also understands); %% is a literal percent sign. Formatting is done here rather than by
// printf so that a user's pattern is never a printf format.
struct FrameNumber {
  std::size_t start = 0;  // of the conversion in the pattern
  std::size_t length = 0;
  int width = 0;
};

std::optional<FrameNumber> find_frame_number(const std::string& pattern) {
  std::optional<FrameNumber> found;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    int width = 0;
    while (j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9' && width < 100)
      width = width * 10 + (pattern[j++] - '0');
    if (j >= pattern.size() || pattern[j] != 'd' || found || width > 12) return std::nullopt;
    found = FrameNumber{i, j + 1 - i, width};
    i = j;
  }
  return found;
}

std::string frame_path(const std::string& pattern, const FrameNumber& number, std::size_t frame) {
  std::string digits = std::to_string(frame);
  if (digits.size() < std::size_t(number.width))
    digits.insert(0, std::size_t(number.width) - digits.size(), '0');
  std::string path;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (i == number.start) {
      path += digits;
      i += number.length - 1;
    } else {
      path += pattern[i];
      if (pattern[i] == '%') ++i;  // "%%"
    }
  }
  return path;
}

std::optional<std::filesystem::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::string dirs = path;
  std::size_t begin = 0;
  while (begin <= dirs.size()) {
    std::size_t end = dirs.find(':', begin);
    if (end == std::string::npos) end = dirs.size();
    const std::filesystem::path candidate =
        std::filesystem::path(end > begin ? dirs.substr(begin, end - begin) : ".") / program;
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate))
      return candidate;
    begin = end + 1;
  }
  return std::nullopt;
}

void create_parent_directory(const std::filesystem::path& file) {
  const std::filesystem::path parent = file.parent_path();
  if (parent.empty()) return;
  std::error_code error;
  std::filesystem::create_directories(parent, error);
  if (error) throw UserError(parent.string() + ": cannot create directory: " + error.message());
}

/// Runs ffmpeg on the frames, into a temporary file renamed onto `video` when ffmpeg succeeds,
/// so that a failed encode leaves no partial video.
void encode_video(const std::filesystem::path& ffmpeg, const std::string& pattern, int fps,
                  const std::filesystem::path& video) {
  create_parent_directory(video);
  std::filesystem::path temporary = video;
  // Keep the extension last: ffmpeg picks the container from it.
  temporary.replace_filename(video.stem().string() + ".tmp" + std::to_string(::getpid()) +
                             video.extension().string());
  std::vector<std::string> args = {
      ffmpeg.string(),   "-nostdin",          "-hide_banner", "-loglevel", "error",    "-y",
      "-framerate",      std::to_string(fps), "-i",           pattern,     "-pix_fmt", "yuv420p",
      temporary.string()};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawn(&pid, ffmpeg.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw UserError(ffmpeg.string() + ": cannot start ffmpeg");
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::error_code ignored;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::filesystem::remove(temporary, ignored);
    throw UserError("ffmpeg failed to encode " + pattern + " into " + video.string() +
                    " (see its messages above)");
  }
  std::error_code error;
  std::filesystem::rename(temporary, video, error);
  if (error) {
    std::filesystem::remove(temporary, ignored);
    throw UserError(video.string() + ": cannot write file: " + error.message());
  }
}

float frame_time(std::size_t frame, std::size_t frames, float duration) {
  if (frames <= 1) return 0.0f;
  return std::min(duration, duration * float(frame) / float(frames - 1));
}

CameraSpec make_camera(const RenderCommand& command, const LoadedAnimation& loaded,
                       ImageSize size) {
  const float aspect = float(size.width) / float(size.height);
  CameraSpec camera =
      frame_bounds(loaded.animation.union_bounds(), aspect, loaded.view_distance, command.fov);
  if (!command.eye.empty()) camera.eye = parse_vec3(command.eye, "--eye");
  if (!command.look_at.empty()) camera.look_at = parse_vec3(command.look_at, "--look-at");
  if (!command.up.empty()) camera.up = parse_vec3(command.up, "--up");
  return camera;
}

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// What a render needs once its options are checked and its animation loaded. Not movable: the
// strategy and the renderer point into `loaded`.
struct RenderJob {
  RenderJob() = default;
  RenderJob(const RenderJob&) = delete;
  RenderJob& operator=(const RenderJob&) = delete;

  std::optional<LoadedAnimation> loaded;
  std::unique_ptr<Strategy> strategy;
  std::optional<Renderer> renderer;
  std::optional<FrameNumber> number;            // with --frames
  std::optional<std::filesystem::path> ffmpeg;  // with --video, on rank 0
};

// --threads 0 is every hardware thread of the machine; ranks that share a machine share them
// out, rather than each start that many threads on the same cores.
unsigned render_threads(const RenderCommand& command, const Ranks& ranks) {
  const auto sharing = unsigned(ranks.count_on_this_machine());
  if (command.threads != 0 || sharing == 1) return command.threads;
  return std::max(1u, std::thread::hardware_concurrency() / sharing);
}

// " on 3 processes" under mpirun, nothing for one.
std::string processes_note(const Ranks& ranks) {
  return ranks.count() > 1 ? " on " + std::to_string(ranks.count()) + " processes" : "";
}

// `counts` are the rays and primary hits, `times` the prepare, trace and shade milliseconds.
void print_single_summary(const RenderCommand& command, const Renderer& renderer,
                          const std::string& out, std::span<const double, 2> counts,
                          std::span<const double, 3> times, const std::string& note) {
  const int samples = renderer.motion_blurred() ? command.samples : 1;
  char blur[96] = "";
  if (renderer.motion_blurred())
    std::snprintf(blur, sizeof blur, ", shutter %g with %d rays per pixel", double(command.shutter),
                  samples);
  std::printf(
      "%s: %dx%d at T=%g%s with %s%s: prepare %.2f ms, trace %.2f ms, shade %.2f ms, "
      "%llu rays, %.4g%% of the primary rays hit\n",
      out.c_str(), renderer.image().width(), renderer.image().height(), double(command.time), blur,
      command.strategy.strategy.c_str(), note.c_str(), times[0], times[1], times[2],
      static_cast<unsigned long long>(counts[0]),
      100.0 * counts[1] / double(renderer.prim_ids().size() * std::size_t(samples)));
}

// Without --frames every rank renders its share of the tiles, and rank 0 ORs the shares'
// images together (Renderer::render with a TileShare) and writes the image.
void render_single(const RenderCommand& command, RenderJob& job, Ranks& ranks) {
  const std::string out = command.out.empty() ? kDefaultImage : command.out;
  Strategy& strategy = *job.strategy;
  Renderer& renderer = *job.renderer;
  const auto start = std::chrono::steady_clock::now();
  strategy.prepare(command.time);
  const double prepare_ms = elapsed_ms(start);
  const FrameStats stats =
      renderer.render(strategy, command.time, TileShare{ranks.rank(), ranks.count()});
  Image image = renderer.image();
  ranks.or_into_root(std::as_writable_bytes(image.pixels()));
  // The rays and hits of every rank; the slowest rank's times, which the frame waited for.
  std::array<double, 2> counts = {double(stats.rays), double(stats.primary_hits)};
  std::array<double, 3> times = {prepare_ms, stats.trace_ms, stats.shade_ms};
  ranks.sum_into_root(counts);
  ranks.max_into_root(times);
  ranks.agree([&] {
    if (!ranks.is_root()) return;
    create_parent_directory(out);
    take(write_png(image, out));
    print_single_summary(command, renderer, out, counts, times, processes_note(ranks));
  });
}

// With --frames rank r renders frames r, r + P, r + 2P, ... of P ranks: dealt out round-robin
// rather than in blocks, so that a stretch of costly frames is shared too.
void render_frames(const RenderCommand& command, RenderJob& job, Ranks& ranks) {
  const std::string pattern = frame_pattern(command);
  const float duration = job.loaded->animation.duration();
  // Summed over this rank's frames: prepare, trace, shade milliseconds.
  std::array<double, 3> sums = {0, 0, 0};
  const auto start = std::chrono::steady_clock::now();
  ranks.agree([&] {
    SharedProgress progress(ranks, command.frames, "render");
    for (auto frame = std::size_t(ranks.rank()); frame < command.frames;
         frame += std::size_t(ranks.count())) {
      if (ranks.another_rank_failed()) break;  // agree() reports it
      const float time = frame_time(frame, command.frames, duration);
      const auto prepare_start = std::chrono::steady_clock::now();
      job.strategy->prepare(time);
      sums[0] += elapsed_ms(prepare_start);
      const FrameStats stats = job.renderer->render(*job.strategy, time);
      sums[1] += stats.trace_ms;
      sums[2] += stats.shade_ms;
      take(write_png(job.renderer->image(), frame_path(pattern, *job.number, frame)));
      progress.advance();
    }
  });
  ranks.sum_into_root(sums);
  if (!ranks.is_root()) return;
  const double total_ms = elapsed_ms(start);
  const double frames = double(command.frames);
  std::printf(
      "%s: %zu frames over T in [0, %g] with %s%s in %.2f s (%.2f fps); per frame: "
      "prepare %.2f ms, trace %.2f ms, shade %.2f ms\n",
      pattern.c_str(), command.frames, double(duration), command.strategy.strategy.c_str(),
      processes_note(ranks).c_str(), total_ms / 1000.0, frames * 1000.0 / total_ms,
      sums[0] / frames, sums[1] / frames, sums[2] / frames);
}

// Checks the options, loads the animation and makes the strategy and the renderer. Every rank
// does it all itself: each finds the same mistakes, and each needs the animation.
std::unique_ptr<RenderJob> set_up(const RenderCommand& command, const Ranks& ranks) {
  // Everything that does not need the animation is checked before loading it, so a typo fails
  // at once rather than after a long load.
  const ImageSize size = parse_size(command.size);
  const bool animated = command.frames_option->count() > 0;
  if (animated && command.time_option->count() > 0)
    throw UserError("--time and --frames exclude each other: one image at T, or N frames");
  if (animated && command.frames < 1) throw UserError("--frames must be at least 1");
  if (command.ao_samples < 0) throw UserError("--ao must not be negative");
  if (!(command.fov > 0.0f && command.fov < 180.0f))
    throw UserError("--fov must be between 0 and 180 degrees (exclusive)");
  if (command.fps < 1) throw UserError("--fps must be at least 1");
  check_motion_blur_options(command.shutter, command.samples);
  auto job = std::make_unique<RenderJob>();
  const std::string pattern = frame_pattern(command);
  if (animated) {
    job->number = find_frame_number(pattern);
    if (!job->number)
      throw UserError("--out '" + pattern +
                      "': with --frames, give a pattern with one frame number such as %04d "
                      "(e.g. out/frame_%04d.png)");
  }
  if (!command.video.empty()) {
    if (!animated) throw UserError("--video needs --frames N: a video of one frame is an image");
    // Only rank 0 encodes; the machines of the others need no ffmpeg.
    if (ranks.is_root()) job->ffmpeg = find_on_path("ffmpeg");
    if (ranks.is_root() && !job->ffmpeg)
      throw UserError(
          "--video: ffmpeg is not on PATH; install ffmpeg, or drop --video and "
          "encode the PNG frames later");
  }

  job->loaded.emplace(take(load_animation(command.animation, command.load)));
  const Animation& animation = job->loaded->animation;
  if (!animated) check_time_in_animation(command.time, animation);
  job->strategy = make_any_strategy(command.strategy.strategy, animation, command.strategy.bih);
  if (command.shutter > 0.0f && !job->strategy->traces_own_time())
    throw UserError("--shutter: strategy '" + command.strategy.strategy +
                    "' traces every ray at the frame's time; motion blur needs one that traces "
                    "each ray at its own: " +
                    own_time_strategy_names());
  RenderOptions options;
  options.width = size.width;
  options.height = size.height;
  options.shadows = command.shadows;
  options.ao_samples = command.ao_samples;
  options.threads = render_threads(command, ranks);
  options.shutter = command.shutter;
  options.samples = command.samples;
  job->renderer.emplace(
      take(Renderer::create(animation, make_camera(command, *job->loaded, size), options)));
  if (animated) create_parent_directory(frame_path(pattern, *job->number, 0));
  return job;
}

void run_render(const RenderCommand& command) {
  Ranks& ranks = cli::ranks();
  std::unique_ptr<RenderJob> job;
  ranks.agree([&] { job = set_up(command, ranks); });
  if (!job->number) return render_single(command, *job, ranks);
  render_frames(command, *job, ranks);
  if (command.video.empty()) return;
  // After every rank's frames are written (render_frames agreed on them).
  ranks.agree([&] {
    if (!ranks.is_root()) return;
    encode_video(*job->ffmpeg, frame_pattern(command), command.fps, command.video);
    std::printf("%s: %zu frames at %d fps\n", command.video.c_str(), command.frames, command.fps);
  });
}

void add_render(CLI::App& app) {
  auto command = std::make_shared<RenderCommand>();
  CLI::App* render = app.add_subcommand(
      "render",
      "Ray trace an animation to PNG: one image at time --time T (default 0), or --frames N "
      "images spread evenly over the whole animation, T = 0 .. K-1 for K keyframes. One primary "
      "ray per pixel, smooth normals, a headlight; shadows and ambient occlusion on request. The "
      "camera is fixed for the whole animation and frames all of it from the front, slightly "
      "above. Prints the time spent preparing the strategy, tracing and shading. Under "
      "'mpirun -n P' (a bihrt built with MPI) the P processes share the work: the --frames "
      "round-robin, each process writing its own frames' files; one image's tiles, rank 0 "
      "gathering them and writing the image. The files are those of one process, byte for byte; "
      "rank 0 alone prints and draws the progress bar.");
  render->add_option("animation", command->animation, kAnimationHelp)->required();
  add_load_options(*render, command->load);
  add_strategy_options(*render, command->strategy);
  render->add_option("--size", command->size, "Image size WIDTHxHEIGHT, each 1 to 8192")
      ->capture_default_str();
  command->time_option =
      render->add_option("--time,-t", command->time,
                         "Global animation time T in keyframes, from 0 to K-1 (fractions blend "
                         "neighbouring keyframes); default 0");
  command->frames_option = render->add_option(
      "--frames,-n", command->frames,
      "Render N frames at T = i (K-1)/(N-1), i = 0..N-1, to the --out pattern, with a progress "
      "bar on a terminal");
  render->add_option("--out,-o", command->out,
                     std::string("Output PNG (default ") + kDefaultImage +
                         "); with --frames, a pattern with one frame number %d or %0Nd "
                         "(default " +
                         kDefaultFramePattern + "). Missing directories are created");
  render->add_flag("--shadows", command->shadows,
                   "Trace one shadow ray per lit pixel to a point light above and behind the "
                   "camera");
  render->add_option("--ao", command->ao_samples,
                     "Ambient occlusion with N cosine-distributed rays per hit pixel, reaching "
                     "a tenth of the scene's diagonal; 0 (default) is off");
  render->add_option("--eye", command->eye,
                     "Camera position x,y,z (default: auto-framed from the bounds of all "
                     "keyframes, at the animation's view distance)");
  render->add_option("--look-at", command->look_at,
                     "Point x,y,z the camera looks at (default: centre of the bounds)");
  render->add_option("--up", command->up, "Camera up direction x,y,z (default 0,1,0)");
  render->add_option("--fov", command->fov, "Vertical field of view in degrees")
      ->capture_default_str();
  render->add_option("--video", command->video,
                     "Also encode the frames into this video (e.g. out.mp4) with ffmpeg, which "
                     "must be on PATH; needs --frames");
  render->add_option("--fps", command->fps, "Frame rate of the --video")->capture_default_str();
  render
      ->add_option("--shutter", command->shutter,
                   "Motion blur: the shutter stays open this long (in keyframes) around each "
                   "frame's time, and every ray sees the mesh at a time of its own in it; "
                   "needs -s precomputed, precomputed-sah, embree-motion or brute-force. 0 "
                   "(default): no blur")
      ->capture_default_str();
  render
      ->add_option("--spp", command->samples,
                   "Rays per pixel under an open --shutter, their times stratified over it "
                   "and their colours averaged (default 1; try 8 or 16 for smooth blur)")
      ->capture_default_str();
  render->add_option("--threads", command->threads,
                     "Rendering threads (of each process under mpirun); 0 (default) uses every "
                     "hardware thread, shared out among the processes of mpirun on one machine");
  render->callback([command] { run_render(*command); });
}

const CommandRegistration registration(50, add_render);

}  // namespace

}  // namespace bihrt::cli
