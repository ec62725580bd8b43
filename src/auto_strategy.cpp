#include "bihrt/auto_strategy.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

#include "batch_clock.hpp"

namespace bihrt {

namespace {

using Clock = std::chrono::steady_clock;

/// The clock of every AutoStrategy's batch timings, made by the first one's constructor.
const BatchClock& batch_clock() {
  static const BatchClock clock;
  return clock;
}

void update(std::optional<double>& average, double sample, bool smoothed) {
  average = average && smoothed ? *average + kAutoSmoothing * (sample - *average) : sample;
}

// The cheapest predicted frame, if any strategy is measured.
std::optional<AutoChoice> cheapest(const AutoEstimates& estimates) {
  std::optional<AutoChoice> best;
  for (const AutoChoice c : kAutoChoices) {
    const auto ms = predicted_frame_ms(estimates, c);
    if (ms && (!best || *ms < *predicted_frame_ms(estimates, *best))) best = c;
  }
  return best;
}

// The least a frame's rays can cost, as far as the figures tell: the frame's rays at
// kAutoFastestTraceShare of the cheapest cost per ray measured (0 before any is measured).
double least_trace_ms(const AutoEstimates& estimates) {
  std::optional<double> fastest_ms_per_ray;
  for (const AutoChoice c : kAutoChoices)
    if (const auto ms = predicted_ms_per_ray(estimates, c))
      fastest_ms_per_ray = std::min(fastest_ms_per_ray.value_or(*ms), *ms);
  return kAutoFastestTraceShare * double(estimates.rays) * fastest_ms_per_ray.value_or(0.0);
}

// Whether `choice` might cost less than `best_ms` at this ray count: a frame costs at least its
// prepare plus least_trace_ms. A strategy that cannot is not served just to be measured.
bool could_win(const AutoEstimates& estimates, AutoChoice choice, double best_ms,
               double least_trace) {
  const std::optional<double>& prepare_ms = estimates[choice].prepare_ms;
  return !prepare_ms || *prepare_ms + least_trace < best_ms;
}

// The first frames, while a cost is missing: of the unmeasured ones that could win, the one
// idle longest.
std::optional<AutoChoice> unmeasured(const AutoEstimates& estimates,
                                     std::optional<AutoChoice> best) {
  const std::optional<double> best_ms =
      best ? predicted_frame_ms(estimates, *best) : std::optional<double>{};
  const double least_trace = least_trace_ms(estimates);
  std::optional<AutoChoice> pick;
  for (const AutoChoice c : kAutoChoices) {
    if (predicted_frame_ms(estimates, c)) continue;
    if (best_ms && !could_win(estimates, c, *best_ms, least_trace)) continue;
    if (!pick || estimates[c].frames_idle > estimates[*pick].frames_idle) pick = c;
  }
  return pick;
}

// The frames a loser predicted `ratio` times dearer than the best frame of `best_ms` may idle
// before it is measured again: its re-measurement costs ratio - 1 best frames' worth, and its
// catch-up on coming back.
double remeasure_period(double ratio, const InnerEstimate& loser, double best_ms) {
  if (loser.frames_measured <= 1)
    return ratio < kAutoColdFactor ? 1.0 : double(kAutoRemeasureFrames);
  const double catch_up = best_ms > 0.0 ? loser.catch_up_ms / best_ms : 0.0;
  return std::clamp((ratio - 1.0 + catch_up) / kAutoRemeasureShare, double(kAutoRemeasureFrames),
                    double(kAutoMaxRemeasureFrames));
}

// An atomic minimum or maximum (std::atomic has no fetch_min before C++26).
template <class Better>
void update_extreme(std::atomic<std::int64_t>& extreme, std::int64_t value, Better better) {
  std::int64_t current = extreme.load(std::memory_order_relaxed);
  while (better(value, current) &&
         !extreme.compare_exchange_weak(current, value, std::memory_order_relaxed)) {
  }
}

}  // namespace

// ---- the decision ------------------------------------------------------------------------

std::string_view auto_choice_name(AutoChoice choice) {
  switch (choice) {
    case AutoChoice::kPrecomputed:
      return "precomputed-sah";
    case AutoChoice::kRefit:
      return "refit";
    case AutoChoice::kLazy:
      return "lazy";
    case AutoChoice::kEager:
      break;
  }
  return "eager";
}

std::optional<double> predicted_ms_per_ray(const AutoEstimates& estimates, AutoChoice choice) {
  const InnerEstimate& inner = estimates[choice];
  if (!inner.ms_per_ray || inner.frames_idle == 0 || !inner.successor) return inner.ms_per_ray;
  const InnerEstimate& successor = estimates[*inner.successor];
  if (!successor.ms_per_ray || !(inner.successor_ms_per_ray > 0.0)) return inner.ms_per_ray;
  return *inner.ms_per_ray * (*successor.ms_per_ray / inner.successor_ms_per_ray);
}

std::optional<double> predicted_frame_ms(const AutoEstimates& estimates, AutoChoice choice) {
  const std::optional<double> ms_per_ray = predicted_ms_per_ray(estimates, choice);
  const std::optional<double>& prepare_ms = estimates[choice].prepare_ms;
  if (!ms_per_ray || !prepare_ms) return std::nullopt;
  return *prepare_ms + double(estimates.rays) * *ms_per_ray;
}

namespace {

// decide_auto_strategy() without the predictions it reports.
AutoDecision choose_among(const AutoEstimates& estimates) {
  const std::optional<AutoChoice> known = cheapest(estimates);
  if (const auto pick = unmeasured(estimates, known)) return {*pick, AutoReason::kExplore, {}};
  const AutoChoice best = *known;
  const double best_ms = *predicted_frame_ms(estimates, best);
  // One re-measurement at a time: the best serves between any two.
  if (estimates[best].frames_idle != 0) return {best, AutoReason::kCheapest, {}};
  const double least_trace = least_trace_ms(estimates);
  std::optional<AutoChoice> due;
  for (const AutoChoice c : kAutoChoices) {
    const auto ms = predicted_frame_ms(estimates, c);
    if (c == best || !ms || !could_win(estimates, c, best_ms, least_trace)) continue;
    const double ratio = best_ms > 0.0 ? *ms / best_ms : 1.0;
    if (double(estimates[c].frames_idle) < remeasure_period(ratio, estimates[c], best_ms)) continue;
    if (!due || estimates[c].frames_idle > estimates[*due].frames_idle) due = c;
  }
  if (due) return {*due, AutoReason::kRemeasure, {}};
  return {best, AutoReason::kCheapest, {}};
}

}  // namespace

AutoDecision decide_auto_strategy(const AutoEstimates& estimates) {
  AutoDecision decision = choose_among(estimates);
  for (std::size_t i = 0; i < kAutoChoiceCount; ++i)
    decision.predicted_ms[i] = predicted_frame_ms(estimates, kAutoChoices[i]);
  return decision;
}

std::string describe(const AutoDecision& decision) {
  static constexpr const char* kReasons[] = {"unmeasured", "cheapest", "re-measured"};
  std::string text = std::string(auto_choice_name(decision.choice)) + " (" +
                     kReasons[std::size_t(decision.reason)] + "; predicted ms:";
  for (std::size_t i = 0; i < kAutoChoiceCount; ++i) {
    char figure[32] = "?";
    if (decision.predicted_ms[i])
      std::snprintf(figure, sizeof figure, "%.2f", *decision.predicted_ms[i]);
    text += std::string(i == 0 ? " " : ", ") + std::string(auto_choice_name(kAutoChoices[i])) +
            " " + figure;
  }
  return text + ")";
}

void record_auto_frame(AutoEstimates& estimates, AutoChoice served, const FrameMeasurement& frame) {
  InnerEstimate& inner = estimates[served];
  const bool consecutive = inner.frames_idle == 0;
  const std::optional<double> expected_ms_per_ray = predicted_ms_per_ray(estimates, served);
  std::optional<AutoChoice> previous;
  for (const AutoChoice c : kAutoChoices) {
    InnerEstimate& other = estimates[c];
    if (c == served || other.frames_idle == kAutoNeverServed) continue;
    if (other.frames_idle == 0) previous = c;
    ++other.frames_idle;
  }
  inner.frames_idle = 0;
  // Many more or fewer rays (a new image size): every figure was measured on other rays. The
  // served one's new figure is taken whole, not averaged with them, and like the idle ones'
  // it counts as measured once, so that each is re-checked soon: the first frame at a new size
  // runs on cold caches, and may be twice the true cost.
  const double change = double(frame.rays) / double(std::max<std::size_t>(estimates.rays, 1));
  const bool resized = estimates.rays > 0 && frame.rays > 0 &&
                       (change > kAutoRaysChange || change < 1.0 / kAutoRaysChange);
  const bool smoothed = consecutive && !resized;
  // A frame without batch rays says nothing of the cost per ray.
  if (frame.rays > 0) {
    const double ms_per_ray = frame.trace_ms / double(frame.rays);
    const bool far_above =
        !resized && expected_ms_per_ray && ms_per_ray > kAutoHiccupFactor * *expected_ms_per_ray;
    if (far_above && !inner.hiccup) {
      // Left out: the figure stays what was expected (for one back from idling, its old one as
      // scaled while it idled).
      inner.ms_per_ray = expected_ms_per_ray;
      inner.hiccup = true;
    } else {
      // The second of two such frames in a row: the view has changed, take it whole.
      update(inner.ms_per_ray, ms_per_ray, smoothed && !far_above);
      inner.hiccup = false;
      ++inner.frames_measured;
    }
  }
  // Refit's rebuild on its first frame back (up to 4.5 ms on the fairy where its refits take
  // 0.3) is the price of measuring it again, not of serving it: taken as its prepare, it kept
  // refit idle for the rest of a fly-through.
  const bool caught_up = frame.prepare_rebuilt && !consecutive;
  if (!consecutive)
    inner.catch_up_ms =
        caught_up && inner.prepare_ms ? std::max(0.0, frame.prepare_ms - *inner.prepare_ms) : 0.0;
  double prepare_ms = frame.prepare_ms;
  if (frame.prepare_rebuilt && consecutive && inner.prepare_ms)
    prepare_ms = *inner.prepare_ms + std::max(0.0, prepare_ms - *inner.prepare_ms) /
                                         double(inner.frames_since_rebuild + 1);
  inner.frames_since_rebuild = frame.prepare_rebuilt ? 0 : inner.frames_since_rebuild + 1;
  if (!(caught_up && inner.prepare_ms)) update(inner.prepare_ms, prepare_ms, smoothed);
  if (resized)
    for (const AutoChoice c : kAutoChoices)
      estimates[c].frames_measured = std::min(estimates[c].frames_measured, 1u);
  estimates.rays = frame.rays;
  // A hand-over: each of the two is from now on scaled by the other's cost per ray.
  if (previous && inner.ms_per_ray) {
    InnerEstimate& before = estimates[*previous];
    before.successor = served;
    before.successor_ms_per_ray = *inner.ms_per_ray;
    if (before.ms_per_ray) {
      inner.successor = *previous;
      inner.successor_ms_per_ray = *before.ms_per_ray;
    }
  }
}

// ---- the frame's tally -------------------------------------------------------------------

void AutoStrategy::FrameTally::add(std::int64_t start_ticks, std::int64_t end_ticks,
                                   std::size_t ray_count) {
  Batches& mine = threads.mine();
  mine.busy_ticks.fetch_add(end_ticks - start_ticks, std::memory_order_relaxed);
  mine.rays.fetch_add(ray_count, std::memory_order_relaxed);
  update_extreme(mine.first_start_ticks, start_ticks, std::less<>{});
  update_extreme(mine.last_end_ticks, end_ticks, std::greater<>{});
}

FrameMeasurement AutoStrategy::FrameTally::take() {
  FrameMeasurement frame;
  std::int64_t busy = 0;
  std::int64_t first = std::numeric_limits<std::int64_t>::max();
  std::int64_t last = std::numeric_limits<std::int64_t>::min();
  threads.for_each([&](Batches& batches) {
    frame.rays += batches.rays.exchange(0, std::memory_order_relaxed);
    busy += batches.busy_ticks.exchange(0, std::memory_order_relaxed);
    first =
        std::min(first, batches.first_start_ticks.exchange(std::numeric_limits<std::int64_t>::max(),
                                                           std::memory_order_relaxed));
    last = std::max(last, batches.last_end_ticks.exchange(std::numeric_limits<std::int64_t>::min(),
                                                          std::memory_order_relaxed));
  });
  if (frame.rays == 0) return frame;
  // The build it is weighed against is parallel wall-clock time, so tracing must be too: the
  // sum over threads counts each millisecond once per thread. The span from the first batch to
  // the last is the wall-clock time, unless one thread called with pauses between its batches
  // (then the sum is smaller, and right).
  frame.trace_ms = double(std::min(busy, last - first)) * batch_clock().ns_per_tick() * 1e-6;
  return frame;
}

/// Times one batch call into the frame's tally.
class AutoStrategy::BatchTimer {
 public:
  BatchTimer(FrameTally& tally, std::size_t rays) : tally_(tally), rays_(rays) {}
  BatchTimer(const BatchTimer&) = delete;
  BatchTimer& operator=(const BatchTimer&) = delete;
  ~BatchTimer() { tally_.add(start_ticks_, batch_clock().ticks(), rays_); }

 private:
  FrameTally& tally_;
  std::size_t rays_;
  std::int64_t start_ticks_ = batch_clock().ticks();
};

// ---- the strategy ------------------------------------------------------------------------

namespace {
BihConfig with_sah(BihConfig config) {
  config.heuristic = SplitHeuristic::kSah;
  return config;
}
}  // namespace

AutoStrategy::AutoStrategy(const Animation& animation, const BihConfig& config)
    : eager_(animation, config),
      refit_(animation, config),
      lazy_(animation, config),
      precomputed_(animation, with_sah(config)) {
  // Made first, so that the warm-up below is the first span its rate is measured over.
  (void)batch_clock();
  // A first build allocates all of a strategy's storage, which costs ten times a rebuild; done
  // here, it belongs to the setup instead of skewing the first measurement.
  const auto start = Clock::now();
  for (const AutoChoice c : {AutoChoice::kEager, AutoChoice::kRefit, AutoChoice::kLazy})
    inner(c).prepare(0.0f);
  // The next ones are a frame's, which tells from the start that a strategy costing more to
  // prepare than another's whole frame need not be tried (decide_auto_strategy()); the fastest
  // of a few, as a busy core may slow any one.
  constexpr int kTimedPrepares = 3;
  for (const AutoChoice c : kAutoChoices)
    for (int k = 0; k < kTimedPrepares; ++k) {
      const auto prepare_start = Clock::now();
      inner(c).prepare(0.0f);
      const double ms =
          std::chrono::duration<double, std::milli>(Clock::now() - prepare_start).count();
      estimates_[c].prepare_ms = std::min(estimates_[c].prepare_ms.value_or(ms), ms);
    }
  warm_up_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Strategy& AutoStrategy::inner(AutoChoice choice) {
  switch (choice) {
    case AutoChoice::kPrecomputed:
      return precomputed_;
    case AutoChoice::kRefit:
      return refit_;
    case AutoChoice::kLazy:
      return lazy_;
    case AutoChoice::kEager:
      break;
  }
  return eager_;
}

std::size_t AutoStrategy::memory_bytes() const {
  return eager_.memory_bytes() + refit_.memory_bytes() + lazy_.memory_bytes() +
         precomputed_.memory_bytes();
}

void AutoStrategy::prepare(float time) {
  FrameMeasurement frame = tally_.take();
  if (served_) {
    frame.prepare_ms = pending_prepare_ms_;
    frame.prepare_rebuilt = pending_rebuilt_;
    record_auto_frame(estimates_, *served_, frame);
  }
  decision_ = decide_auto_strategy(estimates_);
  serve(decision_.choice, time);
}

void AutoStrategy::serve(AutoChoice choice, float time) {
  served_ = choice;
  Strategy& chosen = inner(choice);
  // Back from idling, eager has no batches of its own to tell whether cuts pay; the frames it
  // idled through tell. (Cutting for want of a figure made its first frame back on the fairy,
  // served once in a fly-through, 4.7 ms where the pair trees' took 1.0.)
  if (choice == AutoChoice::kEager) eager_.expect_rays(estimates_.rays);
  const std::size_t rebuilds = refit_.rebuilds();
  const auto start = Clock::now();
  chosen.prepare(time);
  pending_prepare_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  pending_rebuilt_ = refit_.rebuilds() != rebuilds;
  serving_ = &chosen;
}

void AutoStrategy::intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const {
  const BatchTimer timer(tally_, rays.size());
  serving_->intersect_batch(rays, hits);
}

void AutoStrategy::intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                                        std::span<Hit> hits) const {
  const BatchTimer timer(tally_, rays.size());
  serving_->intersect_batch_with(still, rays, hits);
}

void AutoStrategy::occluded_batch(std::span<const Ray> rays,
                                  std::span<std::uint8_t> occluded) const {
  const BatchTimer timer(tally_, rays.size());
  serving_->occluded_batch(rays, occluded);
}

void AutoStrategy::occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                                       std::span<std::uint8_t> occluded) const {
  const BatchTimer timer(tally_, rays.size());
  serving_->occluded_batch_with(still, rays, occluded);
}

}  // namespace bihrt
