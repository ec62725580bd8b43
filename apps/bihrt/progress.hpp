// ProgressBar: one self-redrawing stderr line "label [####....] 12/48 frames  3.1 fps  ETA 0:11",
// shown by default only when stderr is a terminal, so that logs and pipes stay clean.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace bihrt::cli {

class ProgressBar {
 public:
  enum class Shown {
    on_terminal,
    /// For a process that cannot tell: mpirun gives its ranks a pipe for stderr whether or not
    /// its own is a terminal.
    always,
  };
  /// `unit` names what is counted ("frames").
  ProgressBar(std::size_t total, std::string label, std::string unit = "frames",
              Shown shown = Shown::on_terminal);
  /// Ends the line if anything was drawn, so that an error message starts on a line of its own,
  /// after the count reached (a render that failed part of the way shows how far it got).
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Counts `count` more items done and redraws, at most ten times a second (and always for
  /// the last item).
  void advance(std::size_t count = 1);

  bool enabled() const { return enabled_; }

 private:
  using Clock = std::chrono::steady_clock;
  void draw();

  std::size_t total_;
  std::size_t done_ = 0;
  std::string label_;
  std::string unit_;
  bool enabled_;
  bool drawn_ = false;
  std::size_t drawn_done_ = 0;  // the count last drawn
  Clock::time_point start_;
  Clock::time_point last_draw_;
};

}  // namespace bihrt::cli
