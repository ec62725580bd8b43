// bihrt view ANIM: watch the animation ray traced live, switching strategies, resolution,
// shadows and ambient occlusion while it plays. The window itself is in viewer/; this file
// holds the options, which exist (for --help and their checks) in a build without it too.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "bihrt/io/animation_source.hpp"
#include "bihrt/render/camera.hpp"
#include "cli.hpp"
#include "image_size.hpp"
#include "strategy_options.hpp"
#if BIHRT_WITH_VIEWER
#include "viewer/viewer.hpp"
#endif

namespace bihrt::cli {

namespace {

struct ViewCommand {
  std::string animation;
  StrategyOptions strategy;
  std::string size = "400x400";
  std::string window;
  float time = 0.0f;
  float speed = 10.0f;
  bool paused = false;
  bool shadows = false;
  int ao_samples = 0;
  float fov = CameraSpec{}.fov_degrees;
  unsigned threads = 0;
  std::size_t frames = 0;
  std::string screenshot;
  bool hide_overlay = false;
  const CLI::Option* frames_option = nullptr;
};

#if BIHRT_WITH_VIEWER
// The window at start, when --window is not given: the render scaled up by the largest whole
// factor that keeps its longer side within this, so pixels stay square and sharp.
constexpr int kDefaultWindowSide = 800;

ImageSize default_window(ImageSize render) {
  const int longer = std::max(render.width, render.height);
  const int factor = std::max(1, kDefaultWindowSide / longer);
  return {render.width * factor, render.height * factor};
}
#endif

void run_view(const ViewCommand& command) {
#if !BIHRT_WITH_VIEWER
  (void)command;
  throw UserError(
      "view: this bihrt was built without the viewer (BIHRT_WITH_VIEWER=OFF, the default "
      "where SDL2 or Dear ImGui is missing); install libsdl2-dev and libimgui-dev and build "
      "again");
#else
  ViewSettings settings;
  settings.size = parse_size(command.size, "--size");
  settings.window = command.window.empty() ? default_window(settings.size)
                                           : parse_size(command.window, "--window");
  const bool counted = command.frames_option->count() > 0;
  if (counted && command.frames < 1) throw UserError("--frames must be at least 1");
  if (!command.screenshot.empty() && !counted)
    throw UserError("--screenshot needs --frames N: it saves the window after the N-th frame");
  if (!(command.speed >= 0.0f && std::isfinite(command.speed)))
    throw UserError("--speed must be a number of keyframes per second, 0 or more");
  if (command.ao_samples < 0) throw UserError("--ao must not be negative");
  if (!(command.fov > 0.0f && command.fov < 180.0f))
    throw UserError("--fov must be between 0 and 180 degrees (exclusive)");
  settings.strategies = all_strategy_names();
  for (std::size_t i = 0; i < settings.strategies.size(); ++i)
    if (settings.strategies[i] == command.strategy.strategy) settings.strategy = i;
  settings.bih = command.strategy.bih;
  settings.time = command.time;
  settings.speed = command.speed;
  settings.paused = command.paused;
  settings.shadows = command.shadows;
  settings.ao_samples = command.ao_samples;
  settings.fov = command.fov;
  settings.threads = command.threads;
  settings.frames = counted ? command.frames : 0;
  settings.screenshot = command.screenshot;
  settings.hide_overlay = command.hide_overlay;

  const LoadedAnimation loaded = take(load_animation(command.animation));
  check_time_in_animation(command.time, loaded.animation);
  run_viewer(loaded, settings);
#endif
}

void add_view(CLI::App& app) {
  auto command = std::make_shared<ViewCommand>();
  CLI::App* view = app.add_subcommand(
      "view",
      "Watch an animation ray traced live in a window, on every core, with the strategy of your "
      "choice; switch strategies while it plays to see what each costs per frame. The image is "
      "rendered at --size and scaled to the window. The panel (Dear ImGui) chooses the "
      "strategy, plays, pauses and scrubs the time, sets the speed, the render resolution, "
      "shadows and ambient occlusion, and shows the fps and each frame's build/update, trace "
      "and shade milliseconds, with a graph of the last seconds.\n"
      "Keys: 1-9 and 0 choose a strategy (in the order of --strategy's list), space pauses, "
      "left/right step 1/20 keyframe, +/- change the speed, [ and ] the resolution, L shadows, "
      "O ambient occlusion, H hides the panel, R resets the camera, S saves the rendered image "
      "as bihrt_view_NNN.png in the current directory, Esc or Q quits. Drag with the mouse to "
      "orbit, turn the wheel to zoom.\n"
      "Needs a display (X11 or Wayland); without one, run it under xvfb-run.");
  view->add_option("animation", command->animation, kAnimationHelp)->required();
  add_strategy_options(*view, command->strategy);
  view->add_option("--size", command->size,
                   "Render resolution WIDTHxHEIGHT at start, each 1 to 8192; the panel and [ ] "
                   "change it from a quarter to twice this")
      ->capture_default_str();
  view->add_option(
      "--window", command->window,
      "Window size WIDTHxHEIGHT at start (default: --size times the largest whole factor "
      "that keeps its longer side within 800 pixels, at least 1); the window can be resized");
  view->add_option("--time,-t", command->time,
                   "Global animation time T to start at, from 0 to K-1 for K keyframes");
  view->add_option("--speed", command->speed,
                   "Playback speed in keyframes per second; the animation loops")
      ->capture_default_str();
  view->add_flag("--paused", command->paused, "Start paused at --time");
  view->add_flag("--shadows", command->shadows, "Start with shadow rays on (L toggles them)");
  view->add_option("--ao", command->ao_samples,
                   "Ambient occlusion rays per hit pixel; 0 (default) starts with it off and O "
                   "turns it on with 4");
  view->add_option("--fov", command->fov, "Vertical field of view in degrees")
      ->capture_default_str();
  view->add_option("--threads", command->threads,
                   "Rendering threads; 0 (default) uses every hardware thread");
  command->frames_option = view->add_option(
      "--frames,-n", command->frames,
      "Play N frames and exit. Frame i is at T = --time + i * --speed / 30, a fixed 30 fps "
      "clock rather than the wall clock, so a run repeats picture for picture: with "
      "--screenshot and the same camera, the image equals bihrt render --time T");
  view->add_option("--screenshot", command->screenshot,
                   "With --frames: save the window after the last frame as this PNG, panel "
                   "included (see --hide-overlay), and print where the panel was");
  view->add_flag("--hide-overlay", command->hide_overlay,
                 "Start with the panel hidden (H shows it)");
  view->callback([command] { run_view(*command); });
}

const CommandRegistration registration(70, add_view);

}  // namespace

}  // namespace bihrt::cli
