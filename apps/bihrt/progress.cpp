#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace bihrt::cli {

namespace {

constexpr int kBarWidth = 30;

std::string format_duration(double seconds) {
  const auto total = static_cast<long long>(seconds + 0.5);
  char text[32];
  if (total >= 3600)
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60,
                  total % 60);
  else
    std::snprintf(text, sizeof text, "%lld:%02lld", total / 60, total % 60);
  return text;
}

}  // namespace

ProgressBar::ProgressBar(std::size_t total, std::string label, std::string unit, Shown shown)
    : total_(total),
      label_(std::move(label)),
      unit_(std::move(unit)),
      enabled_(shown == Shown::always || ::isatty(STDERR_FILENO) == 1),
      start_(Clock::now()),
      last_draw_(start_) {
  if (enabled_) draw();
}

ProgressBar::~ProgressBar() {
  if (drawn_ && done_ != drawn_done_) draw();
  if (drawn_) std::fputc('\n', stderr);
}

void ProgressBar::advance(std::size_t count) {
  done_ += count;
  if (!enabled_) return;
  const auto now = Clock::now();
  if (done_ < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  draw();
}

void ProgressBar::draw() {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double fraction = total_ > 0 ? double(done_) / double(total_) : 1.0;
  const int filled = static_cast<int>(fraction * kBarWidth);
  std::string bar(std::size_t(filled), '#');
  bar.resize(kBarWidth, '.');
  const double rate = elapsed > 0 ? double(done_) / elapsed : 0.0;
  std::string eta = "--:--";
  if (done_ >= total_)
    eta = format_duration(elapsed) + " total";
  else if (rate > 0)
    eta = "ETA " + format_duration(double(total_ - done_) / rate);
  // \r and the erase-to-end-of-line escape redraw the line in place.
  const std::string rate_unit = unit_ == "frames" ? "fps" : unit_ + "/s";
  std::fprintf(stderr, "\r%s [%s] %zu/%zu %s  %.2f %s  %s\x1b[K", label_.c_str(), bar.c_str(),
               done_, total_, unit_.c_str(), rate, rate_unit.c_str(), eta.c_str());
  std::fflush(stderr);
  drawn_ = true;
  drawn_done_ = done_;
}

}  // namespace bihrt::cli
