// The frame loop of `bihrt view`. Each turn: take the window's events (ImGui's first, then
// ours for keys and the mouse the panel did not take), advance the clock, make the renderer
// again if its camera or options changed, prepare the strategy for T and ray trace the frame
// (bihrt's Renderer, on every core), then show it scaled to the window with the panel over it.
// Paused with nothing changed, it waits for events instead of rendering the same frame again.
#include "viewer.hpp"

#include <SDL.h>
#include <backends/imgui_impl_sdl.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "bihrt/render/camera.hpp"
#include "bihrt/render/png.hpp"
#include "bihrt/render/renderer.hpp"
#include "cli.hpp"
#include "imgui_sdl_renderer.hpp"
#include "strategy_options.hpp"

namespace bihrt::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The resolutions on offer, as multiples of each side of --size.
constexpr float kResolutionScales[] = {0.25f, 0.5f, 0.75f, 1.0f, 1.5f, 2.0f};
constexpr int kStartScale = 3;
constexpr float kPanelWidth = 250.0f;
constexpr float kPanelHeight = 500.0f;
constexpr double kGraphSeconds = 5.0;
constexpr float kStepKeyframes = 0.05f;  // left/right
constexpr float kMaxSpeed = 60.0f;       // keyframes per second
constexpr int kAoSamplesWhenTurnedOn = 4;
constexpr int kMaxAoSamples = 64;
constexpr float kOrbitPerPixel = 0.01f;       // radians of yaw or pitch per pixel dragged
constexpr float kMaxPitch = 1.45f;            // radians: the view never lines up with up
constexpr float kZoomPerWheelStep = 0.9f;     // distance factor per wheel step towards the scene
constexpr double kLongestStepSeconds = 0.25;  // of the playback clock, after a slow frame

// The graph's colours, and the same as text colours for its legend.
constexpr ImU32 kBuildColour = IM_COL32(235, 150, 45, 255);
constexpr ImU32 kTraceColour = IM_COL32(75, 145, 235, 255);
constexpr ImU32 kShadeColour = IM_COL32(95, 205, 95, 255);

ImVec4 text_colour(ImU32 colour) {
  return ImGui::ColorConvertU32ToFloat4(colour);
}

struct SdlDeleter {
  void operator()(SDL_Window* window) const { SDL_DestroyWindow(window); }
  void operator()(SDL_Renderer* renderer) const { SDL_DestroyRenderer(renderer); }
  void operator()(SDL_Texture* texture) const { SDL_DestroyTexture(texture); }
};
template <class T>
using SdlPtr = std::unique_ptr<T, SdlDeleter>;

// SDL's video subsystem for the viewer's lifetime.
struct SdlVideo {
  SdlVideo() {
    if (SDL_Init(SDL_INIT_VIDEO) != 0)
      throw UserError(std::string("view: cannot open a window (") + SDL_GetError() +
                      "); is DISPLAY set? Without a display, run it under xvfb-run");
  }
  ~SdlVideo() { SDL_Quit(); }
  // SDL falls back to a driver without a screen when it finds no display; unless the user
  // asked for that driver (SDL_VIDEODRIVER), a window nobody sees is a mistake to report.
  void require_screen() const {
    const char* driver = SDL_GetCurrentVideoDriver();
    const char* asked = std::getenv("SDL_VIDEODRIVER");
    if (driver == nullptr) return;
    const std::string name = driver;
    if ((name == "offscreen" || name == "dummy") && (asked == nullptr || name != asked))
      throw UserError("view: cannot open a window: no display (SDL found only its '" + name +
                      "' driver); is DISPLAY set? Without a display, run it under xvfb-run");
  }
  SdlVideo(const SdlVideo&) = delete;
  SdlVideo& operator=(const SdlVideo&) = delete;
};

// ImGui's context and its SDL platform backend, for the window's lifetime.
struct ImGuiSession {
  explicit ImGuiSession(SDL_Window* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's directory
    ImGui::StyleColorsDark();
    ImGui_ImplSDL2_InitForSDLRenderer(window);
  }
  ~ImGuiSession() {
    ImGui_ImplSDL2_Shutdown();
    ImGui::DestroyContext();
  }
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
};

SdlPtr<SDL_Window> open_window(const SdlVideo& video, const std::string& title, ImageSize size) {
  video.require_screen();
  SDL_Window* window =
      SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, size.width,
                       size.height, SDL_WINDOW_RESIZABLE);
  if (window == nullptr)
    throw UserError(std::string("view: cannot open a window: ") + SDL_GetError());
  return SdlPtr<SDL_Window>(window);
}

SdlPtr<SDL_Renderer> open_renderer(SDL_Window* window) {
  SDL_Renderer* renderer = SDL_CreateRenderer(window, -1, 0);
  // Whatever SDL picked first (OpenGL, say) may fail on a bare X server; software always works.
  if (renderer == nullptr) renderer = SDL_CreateRenderer(window, -1, SDL_RENDERER_SOFTWARE);
  if (renderer == nullptr)
    throw UserError(std::string("view: cannot draw into the window: ") + SDL_GetError());
  return SdlPtr<SDL_Renderer>(renderer);
}

// The animation loops: past its end, time starts again from 0 (and from the end backwards).
float wrap_time(double time, float duration) {
  if (duration <= 0.0f) return 0.0f;
  if (time > double(duration) || time < 0.0) time = std::fmod(time, double(duration));
  if (time < 0.0) time += double(duration);
  return static_cast<float>(std::clamp(time, 0.0, double(duration)));
}

double ms_since(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// The largest rectangle of the image's shape that fits the window, centred.
SDL_Rect fit(ImageSize image, int window_width, int window_height) {
  const double scale =
      std::min(double(window_width) / image.width, double(window_height) / image.height);
  const int width = std::max(1, static_cast<int>(std::lround(image.width * scale)));
  const int height = std::max(1, static_cast<int>(std::lround(image.height * scale)));
  return {(window_width - width) / 2, (window_height - height) / 2, width, height};
}

// 1, 2 or 5 times a power of ten, at least `value`: the graph's scale.
double nice_ceiling(double value) {
  const double decade = std::pow(10.0, std::floor(std::log10(value)));
  for (double step : {1.0, 2.0, 5.0, 10.0})
    if (step * decade >= value) return step * decade;
  return 10.0 * decade;
}

// What one frame cost, for the panel's figures and graph.
struct FrameRecord {
  double end_s = 0.0;     // wall clock at the end of its render, seconds since the start
  double frame_ms = 0.0;  // since the previous frame's render ended: the whole turn of the loop
  double prepare_ms = 0.0, trace_ms = 0.0, shade_ms = 0.0;
};

class Viewer {
 public:
  Viewer(const LoadedAnimation& loaded, const ViewSettings& settings);
  void run();

 private:
  void handle_event(const SDL_Event& event);
  void handle_key(SDL_Keycode key);
  void select_strategy(std::size_t index);
  void set_scale(int index);
  void step(float keyframes);
  Strategy& strategy();
  ImageSize render_size() const;
  CameraSpec camera_spec(ImageSize size) const;
  void make_renderer();
  void render_frame();
  void draw_panel();
  void draw_graph();
  void save_render();
  void finish(std::size_t frames);
  void show_status(std::string text);
  double now_s() const { return ms_since(start_) / 1000.0; }

  const LoadedAnimation& loaded_;
  const ViewSettings settings_;
  const Clock::time_point start_ = Clock::now();

  // In the order they are made and, backwards, torn down.
  SdlVideo video_;
  SdlPtr<SDL_Window> window_;
  SdlPtr<SDL_Renderer> screen_;
  ImGuiSession imgui_;
  ImGuiSdlRenderer imgui_renderer_;
  SdlPtr<SDL_Texture> texture_;
  ImageSize texture_size_;

  // Strategies made so far, kept so that going back to one (a precomputed tree) is instant.
  std::map<std::string, std::unique_ptr<Strategy>> strategies_;
  std::size_t strategy_index_;
  std::optional<Renderer> renderer_;
  bool renderer_stale_ = true;  // camera or render options changed
  bool frame_stale_ = true;     // the frame shown is not the one asked for
  bool quit_ = false;

  float time_;
  float speed_;
  bool playing_;
  int scale_index_ = kStartScale;
  bool shadows_;
  bool ao_;
  int ao_samples_;
  bool overlay_;
  float yaw_ = 0.0f, pitch_ = 0.0f, zoom_ = 1.0f;  // orbit about the auto-framed camera
  bool dragging_ = false;

  std::deque<FrameRecord> history_;
  double last_frame_end_s_ = 0.0;
  FrameRecord totals_;  // sums over every frame, for --frames' summary
  std::string status_;
  double status_until_s_ = 0.0;
  ImVec2 panel_pos_{0.0f, 0.0f}, panel_size_{0.0f, 0.0f};  // as last drawn; 0: hidden
};

Viewer::Viewer(const LoadedAnimation& loaded, const ViewSettings& settings)
    : loaded_(loaded),
      settings_(settings),
      window_(open_window(video_, "bihrt view " + loaded.label, settings.window)),
      screen_(open_renderer(window_.get())),
      imgui_(window_.get()),
      imgui_renderer_(screen_.get()),
      strategy_index_(settings.strategy),
      time_(settings.time),
      speed_(settings.speed),
      playing_(!settings.paused),
      shadows_(settings.shadows),
      ao_(settings.ao_samples > 0),
      ao_samples_(settings.ao_samples > 0 ? settings.ao_samples : kAoSamplesWhenTurnedOn),
      overlay_(!settings.hide_overlay) {}

void Viewer::run() {
  std::size_t frames = 0;
  Clock::time_point last = Clock::now();
  while (!quit_) {
    SDL_Event event;
    const bool idle = settings_.frames == 0 && !playing_ && !frame_stale_ && !renderer_stale_;
    // Idle, wake at least a few times a second for the status line and the graph.
    if (idle && SDL_WaitEventTimeout(&event, 200) != 0) handle_event(event);
    while (SDL_PollEvent(&event) != 0) handle_event(event);
    if (quit_) break;
    const double step_s = std::min(kLongestStepSeconds, ms_since(last) / 1000.0);
    last = Clock::now();
    if (settings_.frames > 0) {
      if (playing_)
        time_ = wrap_time(double(settings_.time) + double(frames) * double(speed_) / kFixedFps,
                          loaded_.animation.duration());
      frame_stale_ = true;
    } else if (playing_ && speed_ > 0.0f) {
      time_ = wrap_time(double(time_) + step_s * double(speed_), loaded_.animation.duration());
      frame_stale_ = true;
    }
    if (renderer_stale_) make_renderer();
    if (frame_stale_) render_frame();

    ImGui_ImplSDL2_NewFrame();
    ImGui::NewFrame();
    draw_panel();
    ImGui::Render();
    SDL_SetRenderDrawColor(screen_.get(), 0, 0, 0, 255);
    SDL_RenderClear(screen_.get());
    int width = 0, height = 0;
    SDL_GetRendererOutputSize(screen_.get(), &width, &height);
    const SDL_Rect target = fit(texture_size_, width, height);
    SDL_RenderCopy(screen_.get(), texture_.get(), nullptr, &target);
    imgui_renderer_.render(*ImGui::GetDrawData());
    if (settings_.frames > 0 && ++frames == settings_.frames) return finish(frames);
    SDL_RenderPresent(screen_.get());
  }
}

void Viewer::handle_event(const SDL_Event& event) {
  ImGui_ImplSDL2_ProcessEvent(&event);
  const ImGuiIO& io = ImGui::GetIO();
  switch (event.type) {
    case SDL_QUIT:
      quit_ = true;
      break;
    case SDL_WINDOWEVENT:
      if (event.window.event == SDL_WINDOWEVENT_CLOSE) quit_ = true;
      break;
    case SDL_KEYDOWN:
      if (!io.WantTextInput) handle_key(event.key.keysym.sym);
      break;
    case SDL_MOUSEBUTTONDOWN:
      if (event.button.button == SDL_BUTTON_LEFT && !io.WantCaptureMouse) dragging_ = true;
      break;
    case SDL_MOUSEBUTTONUP:
      if (event.button.button == SDL_BUTTON_LEFT) dragging_ = false;
      break;
    case SDL_MOUSEMOTION:
      if (dragging_) {
        yaw_ -= static_cast<float>(event.motion.xrel) * kOrbitPerPixel;
        pitch_ = std::clamp(pitch_ + static_cast<float>(event.motion.yrel) * kOrbitPerPixel,
                            -2.0f * kMaxPitch, 2.0f * kMaxPitch);
        renderer_stale_ = true;
      }
      break;
    case SDL_MOUSEWHEEL:
      if (!io.WantCaptureMouse && event.wheel.y != 0) {
        zoom_ = std::clamp(zoom_ * std::pow(kZoomPerWheelStep, static_cast<float>(event.wheel.y)),
                           0.05f, 20.0f);
        renderer_stale_ = true;
      }
      break;
    default:
      break;
  }
}

void Viewer::handle_key(SDL_Keycode key) {
  switch (key) {
    case SDLK_ESCAPE:
    case SDLK_q:
      quit_ = true;
      break;
    case SDLK_SPACE:
      playing_ = !playing_;
      break;
    case SDLK_LEFT:
      step(-kStepKeyframes);
      break;
    case SDLK_RIGHT:
      step(kStepKeyframes);
      break;
    case SDLK_PLUS:
    case SDLK_EQUALS:
    case SDLK_KP_PLUS:
      speed_ = std::min(kMaxSpeed, speed_ > 0.0f ? speed_ * 1.25f : 1.0f);
      break;
    case SDLK_MINUS:
    case SDLK_KP_MINUS:
      speed_ = speed_ > 0.1f ? speed_ / 1.25f : 0.0f;
      break;
    case SDLK_LEFTBRACKET:
      set_scale(scale_index_ - 1);
      break;
    case SDLK_RIGHTBRACKET:
      set_scale(scale_index_ + 1);
      break;
    case SDLK_l:
      shadows_ = !shadows_;
      renderer_stale_ = true;
      break;
    case SDLK_o:
      ao_ = !ao_;
      renderer_stale_ = true;
      break;
    case SDLK_h:
      overlay_ = !overlay_;
      break;
    case SDLK_r:
      yaw_ = pitch_ = 0.0f;
      zoom_ = 1.0f;
      renderer_stale_ = true;
      break;
    case SDLK_s:
      save_render();
      break;
    default:
      // 1 is the first strategy, ..., 9 the ninth, 0 the tenth.
      if (key >= SDLK_0 && key <= SDLK_9)
        select_strategy(key == SDLK_0 ? 9 : static_cast<std::size_t>(key - SDLK_1));
      break;
  }
}

void Viewer::select_strategy(std::size_t index) {
  if (index >= settings_.strategies.size() || index == strategy_index_) return;
  strategy_index_ = index;
  frame_stale_ = true;
}

void Viewer::set_scale(int index) {
  const int last = static_cast<int>(std::size(kResolutionScales)) - 1;
  index = std::clamp(index, 0, last);
  if (index == scale_index_) return;
  scale_index_ = index;
  renderer_stale_ = true;
}

void Viewer::step(float keyframes) {
  playing_ = false;
  time_ = wrap_time(double(time_) + double(keyframes), loaded_.animation.duration());
  frame_stale_ = true;
}

Strategy& Viewer::strategy() {
  const std::string& name = settings_.strategies[strategy_index_];
  std::unique_ptr<Strategy>& made = strategies_[name];
  if (!made) {
    made = make_any_strategy(name, loaded_.animation, settings_.bih);
    if (made->setup_ms() > 0.0) {
      char text[128];
      std::snprintf(text, sizeof text, "%s: one-time build %.0f ms", name.c_str(),
                    made->setup_ms());
      show_status(text);
    }
  }
  return *made;
}

ImageSize Viewer::render_size() const {
  const float scale = kResolutionScales[scale_index_];
  const auto side = [&](int length) {
    return std::clamp(static_cast<int>(std::lround(static_cast<float>(length) * scale)), 1,
                      kMaxImageSide);
  };
  return {side(settings_.size.width), side(settings_.size.height)};
}

CameraSpec Viewer::camera_spec(ImageSize size) const {
  const float aspect = static_cast<float>(size.width) / static_cast<float>(size.height);
  CameraSpec spec =
      frame_bounds(loaded_.animation.union_bounds(), aspect, loaded_.view_distance, settings_.fov);
  // Unmoved, it is bihrt render's camera to the bit, so the two give the same picture.
  if (yaw_ == 0.0f && pitch_ == 0.0f && zoom_ == 1.0f) return spec;
  const Vec3 offset = spec.eye - spec.look_at;
  const float distance = length(offset);
  const float yaw = std::atan2(offset.x, offset.z) + yaw_;
  const float pitch = std::clamp(std::asin(std::clamp(offset.y / distance, -1.0f, 1.0f)) + pitch_,
                                 -kMaxPitch, kMaxPitch);
  spec.eye =
      spec.look_at + (distance * zoom_) * Vec3{std::cos(pitch) * std::sin(yaw), std::sin(pitch),
                                               std::cos(pitch) * std::cos(yaw)};
  return spec;
}

void Viewer::make_renderer() {
  const ImageSize size = render_size();
  RenderOptions options;
  options.width = size.width;
  options.height = size.height;
  options.shadows = shadows_;
  options.ao_samples = ao_ ? ao_samples_ : 0;
  options.threads = settings_.threads;
  renderer_.reset();  // its buffers go before the new one's are made
  renderer_.emplace(take(Renderer::create(loaded_.animation, camera_spec(size), options)));
  if (texture_ == nullptr || texture_size_.width != size.width ||
      texture_size_.height != size.height) {
    texture_.reset(SDL_CreateTexture(screen_.get(), SDL_PIXELFORMAT_RGB24,
                                     SDL_TEXTUREACCESS_STREAMING, size.width, size.height));
    if (texture_ == nullptr)
      throw UserError("view: cannot make a " + std::to_string(size.width) + "x" +
                      std::to_string(size.height) + " texture: " + SDL_GetError());
    // Nearest-pixel scaling: at 1:1 the window shows the render's own pixels, unfiltered.
    SDL_SetTextureScaleMode(texture_.get(), SDL_ScaleModeNearest);
    texture_size_ = size;
  }
  renderer_stale_ = false;
  frame_stale_ = true;
}

void Viewer::render_frame() {
  Strategy& current = strategy();
  const Clock::time_point start = Clock::now();
  current.prepare(time_);
  FrameRecord record;
  record.prepare_ms = ms_since(start);
  const FrameStats stats = renderer_->render(current, time_);
  record.trace_ms = stats.trace_ms;
  record.shade_ms = stats.shade_ms;
  const Image& image = renderer_->image();
  SDL_UpdateTexture(texture_.get(), nullptr, image.pixels().data(), 3 * image.width());
  frame_stale_ = false;

  record.end_s = now_s();
  // The first frame has no previous one: its render alone, not the start-up before it.
  record.frame_ms = last_frame_end_s_ == 0.0 ? record.prepare_ms + record.trace_ms + record.shade_ms
                                             : 1000.0 * (record.end_s - last_frame_end_s_);
  last_frame_end_s_ = record.end_s;
  history_.push_back(record);
  totals_.prepare_ms += record.prepare_ms;
  totals_.trace_ms += record.trace_ms;
  totals_.shade_ms += record.shade_ms;
  while (!history_.empty() && history_.front().end_s < record.end_s - kGraphSeconds)
    history_.pop_front();
}

void Viewer::draw_panel() {
  panel_pos_ = panel_size_ = ImVec2{0.0f, 0.0f};
  if (!overlay_) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2{0.0f, 0.0f}, ImGuiCond_Always);
  ImGui::SetNextWindowSize(
      ImVec2{std::min(kPanelWidth, io.DisplaySize.x), std::min(kPanelHeight, io.DisplaySize.y)},
      ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.8f);
  ImGui::Begin("bihrt view", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings);
  panel_pos_ = ImGui::GetWindowPos();
  panel_size_ = ImGui::GetWindowSize();
  const Animation& animation = loaded_.animation;
  ImGui::TextWrapped("%s: %zu triangles, %zu keyframes", loaded_.label.c_str(),
                     animation.triangle_count(), animation.keyframe_count());
  ImGui::PushItemWidth(150.0f);

  const auto entry = [&](std::size_t i) {
    return std::to_string((i + 1) % 10) + "  " + settings_.strategies[i];
  };
  if (ImGui::BeginCombo("strategy", entry(strategy_index_).c_str())) {
    for (std::size_t i = 0; i < settings_.strategies.size(); ++i)
      if (ImGui::Selectable(entry(i).c_str(), i == strategy_index_)) select_strategy(i);
    ImGui::EndCombo();
  }
  ImGui::Checkbox("play (space)", &playing_);
  float time = time_;
  if (ImGui::SliderFloat("time", &time, 0.0f, animation.duration(), "T = %.2f")) {
    time_ = time;
    frame_stale_ = true;
  }
  ImGui::SliderFloat("speed", &speed_, 0.0f, kMaxSpeed, "%.1f keyframes/s",
                     ImGuiSliderFlags_Logarithmic);
  const auto size_text = [&](int index) {
    const float scale = kResolutionScales[index];
    const ImageSize size = {
        std::max(1, static_cast<int>(std::lround(float(settings_.size.width) * scale))),
        std::max(1, static_cast<int>(std::lround(float(settings_.size.height) * scale)))};
    return std::to_string(size.width) + "x" + std::to_string(size.height);
  };
  if (ImGui::BeginCombo("resolution", size_text(scale_index_).c_str())) {
    for (int i = 0; i < static_cast<int>(std::size(kResolutionScales)); ++i)
      if (ImGui::Selectable(size_text(i).c_str(), i == scale_index_)) set_scale(i);
    ImGui::EndCombo();
  }
  if (ImGui::Checkbox("shadows (L)", &shadows_)) renderer_stale_ = true;
  if (ImGui::Checkbox("ambient occlusion (O)", &ao_)) renderer_stale_ = true;
  if (ao_ && ImGui::SliderInt("AO rays", &ao_samples_, 1, kMaxAoSamples)) renderer_stale_ = true;
  ImGui::PopItemWidth();
  if (ImGui::Button("save PNG (S)")) save_render();
  ImGui::SameLine();
  if (ImGui::Button("reset camera (R)")) {
    yaw_ = pitch_ = 0.0f;
    zoom_ = 1.0f;
    renderer_stale_ = true;
  }

  ImGui::Separator();
  // Means over the last second's frames: a single frame's figures flicker too fast to read.
  FrameRecord mean;
  int count = 0;
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (!history_.empty() && it->end_s < history_.back().end_s - 1.0) break;
    mean.frame_ms += it->frame_ms;
    mean.prepare_ms += it->prepare_ms;
    mean.trace_ms += it->trace_ms;
    mean.shade_ms += it->shade_ms;
    ++count;
  }
  if (count > 0) {
    const double n = count;
    if (playing_ && count > 1)
      ImGui::Text("%.1f fps, %s at %dx%d", 1000.0 * n / mean.frame_ms,
                  settings_.strategies[strategy_index_].c_str(), texture_size_.width,
                  texture_size_.height);
    else
      ImGui::Text("paused, %s at %dx%d", settings_.strategies[strategy_index_].c_str(),
                  texture_size_.width, texture_size_.height);
    ImGui::TextColored(text_colour(kBuildColour), "build/update %7.2f ms", mean.prepare_ms / n);
    ImGui::TextColored(text_colour(kTraceColour), "trace        %7.2f ms", mean.trace_ms / n);
    ImGui::TextColored(text_colour(kShadeColour), "shade        %7.2f ms", mean.shade_ms / n);
  }
  draw_graph();
  if (!status_.empty() && now_s() < status_until_s_) ImGui::TextWrapped("%s", status_.c_str());
  ImGui::Separator();
  ImGui::TextUnformatted(
      "1-9, 0 strategy     space play\n"
      "left/right step     +/- speed\n"
      "[ ] resolution      L shadows\n"
      "O occlusion         S save PNG\n"
      "R camera            H panel\n"
      "drag orbit, wheel zoom, Esc quit");
  ImGui::End();
}

void Viewer::draw_graph() {
  const ImVec2 size{ImGui::GetContentRegionAvail().x, 70.0f};
  const ImVec2 corner = ImGui::GetCursorScreenPos();
  ImDrawList& draw = *ImGui::GetWindowDrawList();
  draw.AddRectFilled(corner, ImVec2{corner.x + size.x, corner.y + size.y},
                     IM_COL32(15, 15, 15, 220));
  double top_ms = 1.0;
  for (const FrameRecord& record : history_)
    top_ms = std::max(top_ms, record.prepare_ms + record.trace_ms + record.shade_ms);
  top_ms = nice_ceiling(top_ms);
  const double now = history_.empty() ? 0.0 : history_.back().end_s;
  const double pixels_per_s = double(size.x) / kGraphSeconds;
  // A frame is a bar as wide as it lasted, stacked build, trace, shade from the bottom.
  for (const FrameRecord& record : history_) {
    const float right = corner.x + size.x - static_cast<float>((now - record.end_s) * pixels_per_s);
    const float width = std::max(
        1.0f, static_cast<float>(std::min(record.frame_ms, 1000.0) / 1000.0 * pixels_per_s));
    const float left = std::max(corner.x, right - width);
    float bottom = corner.y + size.y;
    for (const auto& [ms, colour] :
         {std::pair{record.prepare_ms, kBuildColour}, std::pair{record.trace_ms, kTraceColour},
          std::pair{record.shade_ms, kShadeColour}}) {
      const float height = static_cast<float>(std::min(ms / top_ms, 1.0) * double(size.y));
      draw.AddRectFilled(ImVec2{left, std::max(corner.y, bottom - height)}, ImVec2{right, bottom},
                         colour);
      bottom -= height;
    }
  }
  char scale[48];
  std::snprintf(scale, sizeof scale, "%g ms", top_ms);
  draw.AddText(ImVec2{corner.x + 3.0f, corner.y + 1.0f}, IM_COL32(220, 220, 220, 255), scale);
  std::snprintf(scale, sizeof scale, "last %g s", kGraphSeconds);
  draw.AddText(ImVec2{corner.x + 3.0f, corner.y + size.y - ImGui::GetTextLineHeight()},
               IM_COL32(160, 160, 160, 255), scale);
  ImGui::Dummy(size);
}

void Viewer::save_render() {
  if (!renderer_) return;
  namespace fs = std::filesystem;
  for (int n = 1; n < 1000; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "bihrt_view_%03d.png", n);
    std::error_code error;
    if (fs::exists(name, error) || error) continue;
    const Result<void> written = write_png(renderer_->image(), name);
    char time[32];
    std::snprintf(time, sizeof time, "%.9g", double(time_));
    if (written) {
      std::printf("%s: %dx%d at T=%s with %s\n", name, renderer_->image().width(),
                  renderer_->image().height(), time, settings_.strategies[strategy_index_].c_str());
      std::fflush(stdout);
      show_status(std::string("saved ") + name);
    } else {
      show_status("cannot save: " + written.error().message);
    }
    return;
  }
  show_status("cannot save: bihrt_view_001.png to _999.png all exist");
}

void Viewer::finish(std::size_t frames) {
  int width = 0, height = 0;
  SDL_GetRendererOutputSize(screen_.get(), &width, &height);
  char time[32];
  std::snprintf(time, sizeof time, "%.9g", double(time_));
  const double n = double(frames);
  std::printf(
      "%zu frames with %s at %dx%d, the last at T=%s; per frame: build/update %.2f ms, trace "
      "%.2f ms, shade %.2f ms\n",
      frames, settings_.strategies[strategy_index_].c_str(), texture_size_.width,
      texture_size_.height, time, totals_.prepare_ms / n, totals_.trace_ms / n,
      totals_.shade_ms / n);
  if (settings_.screenshot.empty()) return;
  Image shot(width, height);
  if (SDL_RenderReadPixels(screen_.get(), nullptr, SDL_PIXELFORMAT_RGB24, shot.pixels().data(),
                           3 * width) != 0)
    throw UserError(std::string("view: cannot read the window back: ") + SDL_GetError());
  const std::filesystem::path out = settings_.screenshot;
  if (out.has_parent_path()) {
    std::error_code error;
    std::filesystem::create_directories(out.parent_path(), error);
    if (error)
      throw UserError(out.parent_path().string() + ": cannot create directory: " + error.message());
  }
  take(write_png(shot, out));
  char panel[96] = "panel hidden";
  if (panel_size_.x > 0.0f)
    std::snprintf(panel, sizeof panel, "panel at %d,%d size %dx%d", static_cast<int>(panel_pos_.x),
                  static_cast<int>(panel_pos_.y), static_cast<int>(std::ceil(panel_size_.x)),
                  static_cast<int>(std::ceil(panel_size_.y)));
  std::printf("%s: the %dx%d window after the last frame; %s\n", out.string().c_str(), width,
              height, panel);
}

void Viewer::show_status(std::string text) {
  status_ = std::move(text);
  status_until_s_ = now_s() + 4.0;
}

}  // namespace

void run_viewer(const LoadedAnimation& loaded, const ViewSettings& settings) {
  Viewer viewer(loaded, settings);
  viewer.run();
}

}  // namespace bihrt::cli
