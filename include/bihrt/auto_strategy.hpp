// AutoStrategy: eager, refit, lazy or precomputed-sah, chosen anew for every frame from costs
// it measures.
//
// They trade off in different ways (README, "What it shows"): eager rebuilds its tree every
// frame and then traces fast; refit updates a tree for less and traces it a little slower;
// lazy builds only what the frame's rays reach, while they trace; precomputed-sah built its
// keyframe-pair trees once, so prepare() is free, but its looser trees trace slower. Which one
// wins depends on how many rays a frame traces and on what they cost, which changes with the
// view. AutoStrategy owns one of each and, in prepare(T), predicts each one's frame as
//
//   prepare_ms + rays * ms_per_ray
//
// from the last frame's ray count and smoothed measurements of its own (lazy's building is in
// its ms_per_ray, as it happens while tracing). A strategy that has not served for a while is
// predicted from its last measurement, scaled by how much the cost per ray of the one that
// took over from it has changed since: a view that brings the mesh closer makes every
// strategy's rays dearer, roughly alike. The decision is the pure function
// choose_auto_strategy() over AutoEstimates, so it can be tested with made-up numbers.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_strategies.hpp"
#include "bihrt/per_thread.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

/// The strategies auto chooses among, in the order in which ties are broken: the one that
/// builds less first.
enum class AutoChoice : std::uint8_t { kPrecomputed, kRefit, kLazy, kEager };
inline constexpr std::size_t kAutoChoiceCount = 4;
inline constexpr std::array<AutoChoice, kAutoChoiceCount> kAutoChoices = {
    AutoChoice::kPrecomputed, AutoChoice::kRefit, AutoChoice::kLazy, AutoChoice::kEager};

/// The strategy's name: "precomputed-sah", "refit", "lazy", "eager".
std::string_view auto_choice_name(AutoChoice choice);

/// A loser is served again, so that a change of view or of motion that makes it the better
/// choice is noticed, after as many frames without serving as keep what its re-measurements
/// cost within kAutoRemeasureShare of the frames between them: a loser predicted r times as
/// dear costs r - 1 frames' worth extra when it serves, so it idles (r - 1) /
/// kAutoRemeasureShare frames, at least kAutoRemeasureFrames and at most
/// kAutoMaxRemeasureFrames. A close call is re-checked every 16 frames (0.3 s at 60 fps), a
/// loser 25% dearer every 62, one 2x as dear every 250. (The square of r times 16, the rule
/// before, cost up to 1/64 of every frame per loser: 3% of the doll's 200x200 frames in a
/// simulation with its measured costs, against 1.3% now; the tests' frame loops say how it
/// follows a changing view.) A loser whose last frame back caught up on the frames it missed
/// (InnerEstimate::catch_up_ms) counts that extra prepare as well: refit, back on the fairy at
/// 200x200, rebuilt its tree in about 1 ms, with frames of 1.4 ms against the pair trees' 1.2,
/// and was re-measured every 33 frames for 13% dearer. A loser measured in one frame only is
/// re-checked after kAutoRemeasureFrames whatever its cost: a first frame runs on cold caches,
/// and its figure may be twice the true one.
inline constexpr double kAutoRemeasureShare = 0.004;
inline constexpr std::uint32_t kAutoRemeasureFrames = 16;
inline constexpr std::uint32_t kAutoMaxRemeasureFrames = 256;

/// How much dearer than the truth a loser's figure from one (cold) frame may be: one predicted
/// within this factor of the best may be the best, and is measured again once the best has
/// served a frame, rather than after kAutoRemeasureFrames.
inline constexpr double kAutoColdFactor = 2.0;

/// The least share of the cheapest cost per ray measured that any strategy is taken to pay:
/// one whose prepare plus its rays at that share would cost more than the best frame is
/// neither tried nor measured again (on Ben close up, eager's 3.5 ms prepare plus half the
/// pair trees' tracing exceeds their whole frame). The built-ins' strategies trace within 1.3x
/// of each other; 0.5 leaves room for trees far tighter than the best measured.
inline constexpr double kAutoFastestTraceShare = 0.5;

/// A frame with this many times more (or fewer) rays than the one before, as when the image
/// size changes, makes the idle strategies' costs per ray provisional (re-checked as if
/// measured in one frame).
inline constexpr double kAutoRaysChange = 2.0;

/// Weight of the newest sample in the moving averages over consecutive frames a strategy
/// serves: about four frames of memory, enough to ride out a preempted build or a busy core.
/// A strategy back from idling takes its new sample whole (record_auto_frame()).
inline constexpr double kAutoSmoothing = 0.25;

/// A frame whose cost per ray exceeds this many times the one predicted for it is taken for a
/// hiccup (a preempted thread, a busy core) and left out; the next such frame of the same
/// strategy is a change of view, and its cost replaces the figure. Averaged in, one frame of a
/// 0.5 ms playback stalled for 5 ms had made the best strategy look 3x as dear, and handed the
/// rest of the playback to a loser (the hand at 200x200: auto 961 fps against
/// precomputed-sah's 1382, refit's 954), since a loser that dear waits
/// kAutoMaxRemeasureFrames to be measured again. The same holds for the best's frame right
/// after a loser's re-measurement, which replaces its figure rather than averaging in.
inline constexpr double kAutoHiccupFactor = 2.0;

/// frames_idle of a strategy that has never served.
inline constexpr std::uint32_t kAutoNeverServed = std::numeric_limits<std::uint32_t>::max();

/// What AutoStrategy knows of one inner strategy.
struct InnerEstimate {
  std::optional<double> ms_per_ray;  ///< wall-clock tracing per ray, smoothed; empty: unmeasured
  std::optional<double> prepare_ms;  ///< its prepare(T), smoothed; empty: unmeasured
  std::uint32_t frames_idle = kAutoNeverServed;  ///< frames since it last served (0: the last)
  std::uint32_t frames_measured = 0;             ///< frames whose rays it traced and timed
  bool hiccup = false;  ///< its last measured frame's cost per ray was left out (kAutoHiccupFactor)
  /// What its last frame back from idling cost to prepare beyond prepare_ms, when that prepare
  /// caught up on the frames it missed (refit's rebuild; FrameMeasurement::prepare_rebuilt), or
  /// 0: part of what measuring it again costs, so it lengthens its remeasurement period.
  double catch_up_ms = 0.0;
  /// Frames it has served in a row since its prepare last rebuilt (refit): a rebuild while
  /// serving counts its excess spread over that many frames and itself, not whole (one in 30
  /// frames of the hand at 200x200 cost 0.4 ms against refit's 0.07, and taken at the moving
  /// average's weight it made refit look 20% dearer and handed the frames to a loser).
  std::uint32_t frames_since_rebuild = 0;
  /// The strategy that served right after it last did, and that one's cost per ray then: its
  /// change since scales ms_per_ray while this one idles.
  std::optional<AutoChoice> successor;
  double successor_ms_per_ray = 0.0;
};

/// Everything choose_auto_strategy() decides from: plain numbers, no clocks.
struct AutoEstimates {
  std::array<InnerEstimate, kAutoChoiceCount> inner;
  std::size_t rays = 0;  ///< rays the last frame traced, taken as the next's

  InnerEstimate& operator[](AutoChoice c) { return inner[std::size_t(c)]; }
  const InnerEstimate& operator[](AutoChoice c) const { return inner[std::size_t(c)]; }
};

/// What one frame cost the strategy that served it.
struct FrameMeasurement {
  std::size_t rays = 0;     ///< rays traced through the batch calls
  double trace_ms = 0.0;    ///< wall-clock time those rays took
  double prepare_ms = 0.0;  ///< its prepare(T)
  /// Whether that prepare rebuilt a tree the strategy otherwise updates from frame to frame
  /// (refit). On a frame back from idling that is catching up on the frames it missed, not its
  /// cost per frame (record_auto_frame()).
  bool prepare_rebuilt = false;
};

/// The cost per ray expected of `choice` in the next frame (see the top of this file), or
/// nothing while unmeasured.
std::optional<double> predicted_ms_per_ray(const AutoEstimates& estimates, AutoChoice choice);

/// The predicted cost of the next frame with `choice`, or nothing while a needed cost is
/// unmeasured.
std::optional<double> predicted_frame_ms(const AutoEstimates& estimates, AutoChoice choice);

/// Why choose_auto_strategy() chose what it chose.
enum class AutoReason : std::uint8_t {
  kExplore,    ///< it was unmeasured (of several, the one idle longest)
  kCheapest,   ///< the cheapest prediction
  kRemeasure,  ///< a loser whose turn to be measured again has come
};

struct AutoDecision {
  AutoChoice choice = AutoChoice::kPrecomputed;
  AutoReason reason = AutoReason::kExplore;
  /// Each strategy's predicted frame, in kAutoChoices' order; empty while unmeasured.
  std::array<std::optional<double>, kAutoChoiceCount> predicted_ms;
};

/// The decision in words: "lazy (cheapest; predicted ms: precomputed-sah 3.10, refit 2.92,
/// lazy 2.50, eager 3.31)".
std::string describe(const AutoDecision& decision);

/// The strategy for the next frame: while any is unmeasured, an unmeasured one (the one idle
/// longest, so that they alternate), unless it cannot win (its prepare_ms plus its rays at
/// kAutoFastestTraceShare of the cheapest cost per ray exceeds the cheapest predicted frame);
/// then the cheapest prediction (a tie: the first in kAutoChoices), unless it served the last
/// frame and a loser that could win has idled its remeasurement period (see
/// kAutoRemeasureFrames; of several, the one idle longest).
AutoDecision decide_auto_strategy(const AutoEstimates& estimates);
inline AutoChoice choose_auto_strategy(const AutoEstimates& estimates) {
  return decide_auto_strategy(estimates).choice;
}

/// Folds the measurements of a frame that `served` served into `estimates`: averaged in if it
/// also served the frame before, else replacing its old costs, which were measured on a view
/// at least one frame old, so that a re-measurement can reverse the decision at once. A lone
/// frame that traced kAutoHiccupFactor times dearer than predicted leaves the figure at the
/// prediction, a rebuild on a frame back from idling (FrameMeasurement::prepare_rebuilt)
/// leaves a measured prepare figure as it was, its excess kept as catch_up_ms, and one while
/// serving counts its excess spread over the frames since the last (frames_since_rebuild).
void record_auto_frame(AutoEstimates& estimates, AutoChoice served, const FrameMeasurement& frame);

/// The strategy named "auto". Costs are measured on the batch calls only, which the renderer
/// always uses; single-ray calls are forwarded untimed, since a clock read per ray would cost
/// about as much as the ray. A ray carrying its own time is seen at that time only while
/// precomputed serves (the others ignore Ray::time, as the Strategy contract allows).
class AutoStrategy final : public Strategy {
 public:
  /// Builds the precomputed-sah trees and the first frame of each other strategy, then times one
  /// more prepare of each as its first prepare_ms (all in setup_ms()); `config`'s heuristic is
  /// overridden for the precomputed trees.
  AutoStrategy(const Animation& animation, const BihConfig& config);

  std::string_view name() const override { return "auto"; }
  /// Records the last frame's costs, chooses, and prepares the chosen strategy only.
  void prepare(float time) override;
  Hit intersect(const Ray& ray) const override { return serving_->intersect(ray); }
  bool occluded(const Ray& ray) const override { return serving_->occluded(ray); }
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                            std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  void occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                           std::span<std::uint8_t> occluded) const override;
  FrameCounters frame_counters() const override { return serving_->frame_counters(); }
  TraversalCounts count_traversal(std::span<const Ray> rays) const override {
    return serving_->count_traversal(rays);
  }
  /// The precomputed trees and the others' first builds, which allocate their storage.
  double setup_ms() const override { return precomputed_.setup_ms() + warm_up_ms_; }
  std::size_t memory_bytes() const override;

  /// The strategy that serves the frame since the last prepare(), and its name.
  const Strategy& serving_strategy() const { return *serving_; }
  std::string_view serving() const { return serving_->name(); }
  /// Why the last prepare() chose the serving strategy.
  const AutoDecision& last_decision() const { return decision_; }
  std::string frame_note() const override { return describe(decision_); }
  /// What the next prepare() decides from (the frame in progress not yet included).
  const AutoEstimates& estimates() const { return estimates_; }

 private:
  /// The batch calls of one frame, added to from many threads at once, each thread's on a
  /// cache line of its own (PerThread: a tile's batches take microseconds, and four atomic
  /// updates of one shared line each cost a tenth of a small frame's tracing). Relaxed atomics
  /// suffice: each field is a sum, minimum or maximum whose order does not matter, and
  /// prepare() reads them only after the frame's threads have finished (the renderer joins
  /// them first). Times are in ticks of the batch clock (src/batch_clock.hpp), which take()
  /// turns into milliseconds.
  struct FrameTally {
    struct Batches {
      std::atomic<std::int64_t> busy_ticks{0};
      std::atomic<std::int64_t> first_start_ticks{std::numeric_limits<std::int64_t>::max()};
      std::atomic<std::int64_t> last_end_ticks{std::numeric_limits<std::int64_t>::min()};
      std::atomic<std::size_t> rays{0};
    };
    PerThread<Batches> threads;

    void add(std::int64_t start_ticks, std::int64_t end_ticks, std::size_t ray_count);
    /// Takes the frame's measurement and starts a new frame. Between frames only.
    FrameMeasurement take();
  };
  class BatchTimer;

  void serve(AutoChoice choice, float time);

  Strategy& inner(AutoChoice choice);

  EagerStrategy eager_;
  RefitStrategy refit_;
  LazyStrategy lazy_;
  PrecomputedStrategy precomputed_;
  Strategy* serving_ = &precomputed_;
  std::optional<AutoChoice> served_;  // empty before the first prepare()
  double pending_prepare_ms_ = 0.0;   // the serving strategy's prepare of the frame in progress
  bool pending_rebuilt_ = false;      // and whether it rebuilt (FrameMeasurement)
  AutoDecision decision_;
  AutoEstimates estimates_;
  double warm_up_ms_ = 0.0;
  mutable FrameTally tally_;
};

/// What serves `strategy`'s frames: the inner strategy of an AutoStrategy, else `strategy`.
inline const Strategy& serving_strategy(const Strategy& strategy) {
  const auto* automatic = dynamic_cast<const AutoStrategy*>(&strategy);
  return automatic ? automatic->serving_strategy() : strategy;
}

}  // namespace bihrt
