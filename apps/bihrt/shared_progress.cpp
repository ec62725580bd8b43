#include "shared_progress.hpp"

#include <utility>

namespace bihrt::cli {

SharedProgress::SharedProgress(Ranks& ranks, std::size_t total, std::string label) : ranks_(ranks) {
  if (!ranks.is_root()) return;
  bar_.emplace(total, std::move(label), "frames",
               ranks.count() > 1 ? ProgressBar::Shown::always : ProgressBar::Shown::on_terminal);
}

SharedProgress::~SharedProgress() {
  if (!bar_) {
    ranks_.report_progress(done_, true);
    return;
  }
  // A bar that is full has drawn itself for the last time already.
  if (const std::size_t more = ranks_.collect_progress(true); more > 0) bar_->advance(more);
}

void SharedProgress::advance() {
  ++done_;
  if (bar_)
    bar_->advance(1 + ranks_.collect_progress(false));
  else
    ranks_.report_progress(done_, false);
}

}  // namespace bihrt::cli
