// The window of `bihrt view`: the animation ray traced live through any strategy, with Dear
// ImGui controls over it. Built only with BIHRT_WITH_VIEWER (SDL2 and Dear ImGui); everything
// here that the library would not do (a window, a clock, key presses) stays in the app.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "bihrt/bih/bih_config.hpp"
#include "bihrt/io/animation_source.hpp"
#include "image_size.hpp"

namespace bihrt::cli {

/// Everything `bihrt view` was asked for, checked already.
struct ViewSettings {
  std::vector<std::string> strategies;  ///< the chooser's entries, in number-key order
  std::size_t strategy = 0;             ///< index into strategies
  BihConfig bih;
  ImageSize size;    ///< render resolution at start
  ImageSize window;  ///< window size at start
  float time = 0.0f;
  float speed = 10.0f;  ///< keyframes per second of playback
  bool paused = false;
  bool shadows = false;
  int ao_samples = 0;  ///< 0: ambient occlusion off at start
  float fov = 40.0f;
  unsigned threads = 0;
  std::size_t frames = 0;  ///< 0: play until the user quits; N: play N frames and exit
  std::string screenshot;  ///< with frames: where the last frame's window goes as PNG
  bool hide_overlay = false;
};

/// With `frames`, frame i is at T = time + i * speed / kFixedFps (wrapped to the animation), a
/// fixed clock instead of the wall clock, so that a run can be repeated picture for picture.
inline constexpr double kFixedFps = 30.0;

/// Opens the window and plays `loaded` until the user quits, or for settings.frames frames.
/// A window that cannot be opened or a screenshot that cannot be written is a UserError.
void run_viewer(const LoadedAnimation& loaded, const ViewSettings& settings);

}  // namespace bihrt::cli
