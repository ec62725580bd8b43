// SharedProgress: one progress bar over the items (frames) that every rank renders, drawn by
// rank 0 alone from its own count and the counts the other ranks report (Ranks::report_progress).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "progress.hpp"
#include "ranks.hpp"

namespace bihrt::cli {

class SharedProgress {
 public:
  /// `total` is every rank's items together.
  SharedProgress(Ranks& ranks, std::size_t total, std::string label);
  /// Elsewhere than on rank 0, tells rank 0 that this rank has finished (done or failed); on
  /// rank 0, waits until every rank has, so that the bar ends at the count they reached and
  /// no report is left unread.
  ~SharedProgress();
  SharedProgress(const SharedProgress&) = delete;
  SharedProgress& operator=(const SharedProgress&) = delete;

  /// Counts one more item done by this rank; rank 0 also takes in what the others reported.
  void advance();

 private:
  Ranks& ranks_;
  std::optional<ProgressBar> bar_;  // on rank 0
  std::size_t done_ = 0;            // by this rank
};

}  // namespace bihrt::cli
