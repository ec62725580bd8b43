// The auto strategy: its hits against the brute-force reference whichever inner strategy serves,
// what it measures from the batch calls, and its decision, on made-up costs so that the choice
// is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "../src/batch_clock.hpp"
#include "bihrt/auto_strategy.hpp"
#include "strategy_checks.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

// --- the real strategy ----------------------------------------------------------------------

bool same_t(float a, float b) {
  return std::fabs(a - b) <= 1e-5f * std::max(std::fabs(a), 1.0f);
}

TEST(AutoStrategy, MatchesBruteForceWhicheverStrategyServes) {
  const Animation soup = test::make_triangle_soup(3000, 5, 0.2f, 11);
  AutoStrategy strategy(soup, {});
  std::vector<std::string> served;
  std::uint32_t seed = 1;
  for (float time : {0.0f, 0.37f, 1.5f, 2.999f, 4.0f, 3.2f, 0.8f}) {
    strategy.prepare(time);
    served.emplace_back(strategy.serving());
    const auto rays = test::make_test_rays(soup, time, 3000, seed++);
    const auto expected = test::reference_hits(soup, time, rays);
    std::vector<Hit> hits(rays.size());
    std::vector<std::uint8_t> occluded(rays.size());
    strategy.intersect_batch(rays, hits);
    strategy.occluded_batch(rays, occluded);
    std::size_t found = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      found += expected[i].found();
      ASSERT_EQ(hits[i].prim, expected[i].prim) << served.back() << " T=" << time << " ray " << i;
      ASSERT_TRUE(!expected[i].found() || same_t(hits[i].t, expected[i].t)) << "ray " << i;
      ASSERT_EQ(occluded[i] != 0, expected[i].found()) << served.back() << " ray " << i;
    }
    EXPECT_GE(found, rays.size() / 10) << "too few hits to be a meaningful test";
    // The single-ray calls forward to the same strategy.
    const auto single = test::compare_hits(soup, time, strategy, rays, expected);
    EXPECT_TRUE(single.perfect()) << served.back() << ": " << single.first_failure;
    // Counters are the serving strategy's: eager builds every node, precomputed none.
    if (served.back() == "eager") {
      EXPECT_GT(strategy.frame_counters().nodes_built, 0u);
    }
    if (served.back() == "precomputed-sah") {
      EXPECT_EQ(strategy.frame_counters().nodes_built, 0u);
    }
  }
  // Exploration serves each once before any comparison, in kAutoChoices' order (the one that
  // builds least first), so every inner strategy has been checked above.
  ASSERT_GE(served.size(), kAutoChoiceCount);
  for (std::size_t i = 0; i < kAutoChoiceCount; ++i)
    EXPECT_EQ(served[i], auto_choice_name(kAutoChoices[i]));
}

TEST(AutoStrategy, MeasuresTheBatchCallsOfEachFrame) {
  const Animation soup = test::make_triangle_soup(4000, 3, 0.2f, 4);
  const auto before = std::chrono::steady_clock::now();
  AutoStrategy strategy(soup, {});
  const double made_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before).count();
  EXPECT_EQ(strategy.name(), "auto");
  // The setup is part of making the strategy: measured, and no longer than making it took.
  EXPECT_GT(strategy.setup_ms(), 0.0);
  EXPECT_LE(strategy.setup_ms(), made_ms);
  const auto rays = test::make_test_rays(soup, 0.5f, 2000, 9);
  std::vector<Hit> hits(rays.size());
  std::vector<std::uint8_t> occluded(rays.size());
  for (std::size_t frame = 0; frame < kAutoChoiceCount; ++frame) {
    strategy.prepare(0.5f);
    strategy.intersect_batch(rays, hits);
    strategy.occluded_batch(std::span(rays).first(500), std::span(occluded).first(500));
    strategy.intersect(rays.front());  // single rays are not counted
  }
  strategy.prepare(0.5f);
  const AutoEstimates& e = strategy.estimates();
  EXPECT_EQ(e.rays, rays.size() + 500);
  for (const AutoChoice c : kAutoChoices) {
    ASSERT_TRUE(e[c].ms_per_ray && e[c].prepare_ms) << auto_choice_name(c);
    EXPECT_GT(*e[c].ms_per_ray, 0.0) << auto_choice_name(c);
    EXPECT_GE(*e[c].prepare_ms, 0.0) << auto_choice_name(c);
  }
  EXPECT_GT(*e[AutoChoice::kEager].prepare_ms, 0.0) << "a rebuild takes time";
  // It holds all four: at least eager's tree twice (eager's, refit's) and the pair trees.
  EXPECT_GT(strategy.memory_bytes(), [&] {
    EagerStrategy eager(soup, {});
    eager.prepare(0.5f);
    BihConfig sah;
    sah.heuristic = SplitHeuristic::kSah;
    return 2 * eager.memory_bytes() + PrecomputedStrategy(soup, sah).memory_bytes();
  }());
}

TEST(AutoStrategy, TimesEachStrategysBatchesAsTheWallClockDoes) {
  const Animation soup = test::make_triangle_soup(4000, 3, 0.2f, 5);
  AutoStrategy strategy(soup, {});
  const auto rays = test::make_test_rays(soup, 0.5f, 40000, 3);
  std::vector<Hit> hits(rays.size());
  // Exploration serves each strategy once: its first figure is that frame's, taken whole.
  strategy.prepare(0.5f);
  for (std::size_t frame = 0; frame < kAutoChoiceCount; ++frame) {
    const std::string served(strategy.serving());
    const auto start = std::chrono::steady_clock::now();
    strategy.intersect_batch(rays, hits);
    const double wall_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    strategy.prepare(0.5f);
    const AutoChoice measured = kAutoChoices[frame];
    ASSERT_EQ(served, auto_choice_name(measured));
    const double traced_ms = *strategy.estimates()[measured].ms_per_ray * double(rays.size());
    // The batch clock's figure is within the timer's own cost and its rate's error of the
    // steady clock's around the call.
    EXPECT_LE(traced_ms, wall_ms * 1.01) << served;
    EXPECT_GE(traced_ms, wall_ms * 0.9) << served;
  }
}

TEST(BatchClock, TicksTurnIntoTheNanosecondsOfTheSteadyClock) {
  const BatchClock clock;
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto steady_start = std::chrono::steady_clock::now();
  const std::int64_t start = clock.ticks();
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const std::int64_t end = clock.ticks();
  const double steady_ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - steady_start)
          .count();
  ASSERT_GT(end, start);
  const double clock_ns = double(end - start) * clock.ns_per_tick();
  EXPECT_NEAR(clock_ns, steady_ns, 0.02 * steady_ns)
      << (clock.counts_tsc() ? "time-stamp counter" : "steady_clock");
}

TEST(AutoStrategy, CountsEveryRayWhenManyThreadsTraceAtOnce) {
  const Animation soup = test::make_triangle_soup(3000, 2, 0.1f, 6);
  AutoStrategy strategy(soup, {});
  const auto rays = test::make_test_rays(soup, 0.0f, 1024, 2);
  constexpr int kThreads = 4;
  constexpr std::size_t kTile = 64;
  for (int frame = 0; frame < 3; ++frame) {
    strategy.prepare(0.0f);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&] {
        std::vector<Hit> hits(kTile);
        std::vector<std::uint8_t> occluded(kTile);
        for (std::size_t first = 0; first < rays.size(); first += kTile) {
          strategy.intersect_batch(std::span(rays).subspan(first, kTile), hits);
          strategy.occluded_batch(std::span(rays).subspan(first, kTile), occluded);
        }
      });
    for (auto& thread : threads) thread.join();
  }
  strategy.prepare(0.0f);
  EXPECT_EQ(strategy.estimates().rays, 2 * kThreads * rays.size());
}

// --- the decision on made-up costs ----------------------------------------------------------

/// A strategy's true costs: prepare(T), then each ray.
struct Costs {
  double prepare_ms = 0.0;
  double ms_per_ray = 0.0;
  double frame_ms(std::size_t rays) const { return prepare_ms + double(rays) * ms_per_ray; }
};
using AllCosts = std::array<Costs, kAutoChoiceCount>;  // in kAutoChoices' order

// Roughly the fairy on two cores: precomputed prepares nothing and traces slowest, lazy
// prepares little and its rays pay for what they build, refit updates its tree in 2 ms, eager
// rebuilds in 5 ms and traces fastest. Each is the cheapest over a range of ray counts:
// precomputed below 100,000, lazy to 214,286, refit to 375,000, eager above.
constexpr AllCosts kCosts = {{{0.0, 1.8e-4}, {2.0, 1.68e-4}, {0.5, 1.75e-4}, {5.0, 1.6e-4}}};

const Costs& costs_of(const AllCosts& costs, AutoChoice c) {
  return costs[std::size_t(c)];
}

/// Estimates that know `costs` exactly, each strategy `idle` frames idle.
AutoEstimates measured(std::size_t rays, const AllCosts& costs = kCosts, std::uint32_t idle = 1) {
  AutoEstimates e;
  for (const AutoChoice c : kAutoChoices) {
    e[c].ms_per_ray = costs_of(costs, c).ms_per_ray;
    e[c].prepare_ms = costs_of(costs, c).prepare_ms;
    e[c].frames_idle = idle;
    e[c].frames_measured = 2;
  }
  e.rays = rays;
  return e;
}

TEST(AutoDecision, PredictsPreparePlusTracing) {
  const AutoEstimates e = measured(1000);
  for (const AutoChoice c : kAutoChoices)
    EXPECT_DOUBLE_EQ(*predicted_frame_ms(e, c), costs_of(kCosts, c).frame_ms(1000));
  AutoEstimates unprepared = e;
  unprepared[AutoChoice::kRefit].prepare_ms.reset();
  EXPECT_FALSE(predicted_frame_ms(unprepared, AutoChoice::kRefit));
  EXPECT_FALSE(predicted_frame_ms(AutoEstimates{}, AutoChoice::kPrecomputed));
}

TEST(AutoDecision, EachWinsItsRangeOfRayCounts) {
  const auto choice = [](std::size_t rays) { return decide_auto_strategy(measured(rays)); };
  EXPECT_EQ(choice(0).choice, AutoChoice::kPrecomputed);
  EXPECT_EQ(choice(40'000).choice, AutoChoice::kPrecomputed);
  EXPECT_EQ(choice(99'000).choice, AutoChoice::kPrecomputed);
  EXPECT_EQ(choice(101'000).choice, AutoChoice::kLazy);
  EXPECT_EQ(choice(200'000).choice, AutoChoice::kLazy);
  EXPECT_EQ(choice(230'000).choice, AutoChoice::kRefit);
  EXPECT_EQ(choice(370'000).choice, AutoChoice::kRefit);
  EXPECT_EQ(choice(380'000).choice, AutoChoice::kEager);
  EXPECT_EQ(choice(640'000).choice, AutoChoice::kEager);
  EXPECT_EQ(choice(640'000).reason, AutoReason::kCheapest);
  // Trees that trace faster per ray and build nothing win at any ray count.
  AllCosts faster = kCosts;
  faster[0].ms_per_ray = 1.5e-4;
  EXPECT_EQ(decide_auto_strategy(measured(10'000'000, faster)).choice, AutoChoice::kPrecomputed);
}

TEST(AutoDecision, ExploresWhatIsUnmeasuredOneAfterAnother) {
  AutoEstimates none;
  for (const AutoChoice c : kAutoChoices) {
    const AutoDecision d = decide_auto_strategy(none);
    EXPECT_EQ(d.choice, c);
    EXPECT_EQ(d.reason, AutoReason::kExplore);
    // It served a frame without batch rays: still unmeasured, but now the latest served.
    for (InnerEstimate& inner : none.inner)
      if (inner.frames_idle != kAutoNeverServed) ++inner.frames_idle;
    none[c].frames_idle = 0;
  }
  // All served, none measured: the one idle longest.
  EXPECT_EQ(choose_auto_strategy(none), AutoChoice::kPrecomputed);

  // A ray count that favours the measured ones does not stop another's first measurement.
  AutoEstimates no_eager = measured(10);
  no_eager[AutoChoice::kEager] = {};
  EXPECT_EQ(choose_auto_strategy(no_eager), AutoChoice::kEager);
  AutoEstimates lazy_traced_but_unprepared = measured(10);
  lazy_traced_but_unprepared[AutoChoice::kLazy].prepare_ms.reset();
  EXPECT_EQ(choose_auto_strategy(lazy_traced_but_unprepared), AutoChoice::kLazy);
  AutoEstimates no_precomputed = measured(10'000'000);
  no_precomputed[AutoChoice::kPrecomputed] = {};
  EXPECT_EQ(choose_auto_strategy(no_precomputed), AutoChoice::kPrecomputed);
}

TEST(AutoDecision, DoesNotTryWhatCannotWin) {
  // Only precomputed measured (1000 rays: 0.18 ms a frame); the others' prepare alone is known.
  AutoEstimates e = measured(1000);
  for (const AutoChoice c : {AutoChoice::kRefit, AutoChoice::kLazy, AutoChoice::kEager}) {
    e[c] = InnerEstimate{};
    e[c].prepare_ms = costs_of(kCosts, c).prepare_ms;
  }
  e[AutoChoice::kPrecomputed].frames_idle = 0;
  // Refit's 2 ms, lazy's 0.5 and eager's 5 each exceed precomputed's whole frame.
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  EXPECT_EQ(decide_auto_strategy(e).reason, AutoReason::kCheapest);
  // At 100,000 rays (18 ms) every one of them might win: tried in turn.
  e.rays = 100'000;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kRefit);
  EXPECT_EQ(decide_auto_strategy(e).reason, AutoReason::kExplore);
  // Between: only lazy might.
  e.rays = 10'000;  // 1.8 ms
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kLazy);
  // A prepare below the best frame is not enough: its rays cost at least kAutoFastestTraceShare
  // of the cheapest cost per ray measured. At 40,000 rays, with refit and lazy measured too,
  // precomputed's frame is 7.2 ms, and eager's 5 ms prepare plus 40,000 rays at half of refit's
  // 1.68e-4 ms (8.4 ms) cannot beat it.
  e.rays = 40'000;
  for (const AutoChoice c : {AutoChoice::kRefit, AutoChoice::kLazy}) {
    e[c].ms_per_ray = costs_of(kCosts, c).ms_per_ray;
    e[c].frames_measured = 2;
    e[c].frames_idle = 1;
  }
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  e[AutoChoice::kEager].prepare_ms = 3.0;  // 6.4 ms: it might
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kEager);
  EXPECT_EQ(decide_auto_strategy(e).reason, AutoReason::kExplore);
}

TEST(AutoDecision, RemeasuresALoserSoonerTheCloserItIs) {
  // 90,000 rays: precomputed 16.2 ms, lazy 16.25 and refit 17.12 (1.003 and 1.057 times as
  // dear: due after kAutoRemeasureFrames idle), eager 19.4 (1.198 times: 0.198 /
  // kAutoRemeasureShare, after 49.4).
  AutoEstimates e = measured(90'000, kCosts, kAutoRemeasureFrames - 1);
  e[AutoChoice::kPrecomputed].frames_idle = 0;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  e[AutoChoice::kLazy].frames_idle = kAutoRemeasureFrames;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kLazy);
  EXPECT_EQ(decide_auto_strategy(e).reason, AutoReason::kRemeasure);
  e[AutoChoice::kLazy].frames_idle = 0;
  e[AutoChoice::kRefit].frames_idle = 0;
  e[AutoChoice::kEager].frames_idle = 49;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  e[AutoChoice::kEager].frames_idle = 50;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kEager);
  // One whose last frame back caught up for 3.24 ms (0.2 of the best frame) waits longer:
  // (0.198 + 0.2) / kAutoRemeasureShare, 99.5 frames.
  e[AutoChoice::kEager].catch_up_ms = 3.24;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  e[AutoChoice::kEager].frames_idle = 99;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  e[AutoChoice::kEager].frames_idle = 100;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kEager);
  e[AutoChoice::kEager].catch_up_ms = 0.0;
  e[AutoChoice::kEager].frames_idle = 50;
  // Of several due, the one idle longest.
  e[AutoChoice::kRefit].frames_idle = 51;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kRefit);
  // Never two re-measurements in a row: the best serves between them.
  e[AutoChoice::kPrecomputed].frames_idle = 1;
  EXPECT_EQ(decide_auto_strategy(e).choice, AutoChoice::kPrecomputed);
  EXPECT_EQ(decide_auto_strategy(e).reason, AutoReason::kCheapest);

  // A loser twice as dear waits 1 / kAutoRemeasureShare (250) frames, and no loser longer than
  // the cap.
  AllCosts twice = kCosts;
  for (Costs& c : twice) c = {0.0, 2e-4};
  twice[0].ms_per_ray = 1e-4;
  AutoEstimates far = measured(1000, twice, 249);
  far[AutoChoice::kPrecomputed].frames_idle = 0;
  EXPECT_EQ(choose_auto_strategy(far), AutoChoice::kPrecomputed);
  far[AutoChoice::kEager].frames_idle = 251;
  EXPECT_EQ(choose_auto_strategy(far), AutoChoice::kEager);
  AllCosts dear = twice;
  for (Costs& c : dear) c.ms_per_ray = 2e-3;  // 20 times precomputed's
  dear[0].ms_per_ray = 1e-4;
  AutoEstimates capped = measured(1000, dear, kAutoMaxRemeasureFrames - 1);
  capped[AutoChoice::kPrecomputed].frames_idle = 0;
  EXPECT_EQ(choose_auto_strategy(capped), AutoChoice::kPrecomputed);
  capped[AutoChoice::kEager].frames_idle = kAutoMaxRemeasureFrames;
  EXPECT_EQ(choose_auto_strategy(capped), AutoChoice::kEager);
  // One that cannot win is not measured again, however long it idles: eager's prepare of 10 ms
  // plus its rays at kAutoFastestTraceShare of precomputed's cost exceed precomputed's 0.1 ms
  // frame. Until the frames grow: at 1,000,000 rays (100 ms) that floor is 60 ms.
  AutoEstimates hopeless = capped;
  hopeless[AutoChoice::kEager].prepare_ms = 10.0;
  EXPECT_EQ(choose_auto_strategy(hopeless), AutoChoice::kPrecomputed);
  hopeless.rays = 1'000'000;
  EXPECT_EQ(choose_auto_strategy(hopeless), AutoChoice::kEager);
  // Measured in one frame only, on cold caches perhaps: back after kAutoRemeasureFrames anyway.
  AutoEstimates once = measured(1000, dear, 0);
  once[AutoChoice::kLazy].frames_measured = 1;
  once[AutoChoice::kLazy].frames_idle = kAutoRemeasureFrames - 1;
  EXPECT_EQ(choose_auto_strategy(once), AutoChoice::kPrecomputed);
  once[AutoChoice::kLazy].frames_idle = kAutoRemeasureFrames;
  EXPECT_EQ(choose_auto_strategy(once), AutoChoice::kLazy);
  // Unless that figure is within kAutoColdFactor of the best's: then the loser may be the best,
  // and is measured again once the best has served a frame. At 1000 rays: precomputed 0.18 ms,
  // refit 2.168 (12 times dearer), eager 5.16; lazy 0.675 (3.75 times) at first.
  AutoEstimates cold = measured(1000, kCosts, 1);
  cold[AutoChoice::kPrecomputed].frames_idle = 0;
  for (const AutoChoice c : kAutoChoices) cold[c].frames_measured = 1;
  EXPECT_EQ(choose_auto_strategy(cold), AutoChoice::kPrecomputed);
  cold[AutoChoice::kLazy].prepare_ms = 0.0;
  cold[AutoChoice::kLazy].ms_per_ray = 0.3e-3;  // 0.3 ms: within twice 0.18
  EXPECT_EQ(decide_auto_strategy(cold).choice, AutoChoice::kLazy);
  EXPECT_EQ(decide_auto_strategy(cold).reason, AutoReason::kRemeasure);
  cold[AutoChoice::kLazy].frames_measured = 2;  // measured twice: it waits its period
  EXPECT_EQ(choose_auto_strategy(cold), AutoChoice::kPrecomputed);
  cold[AutoChoice::kLazy].frames_measured = 1;
  cold[AutoChoice::kLazy].ms_per_ray = 0.4e-3;  // 0.4 ms: more than twice 0.18
  EXPECT_EQ(choose_auto_strategy(cold), AutoChoice::kPrecomputed);
}

TEST(AutoDecision, SaysWhatItChoseAndWhy) {
  // 1000 rays: 0.18 ms, 2 + 0.168, 0.5 + 0.175 and 5 + 0.16.
  EXPECT_EQ(describe(decide_auto_strategy(measured(1000))),
            "precomputed-sah (cheapest; predicted ms: precomputed-sah 0.18, refit 2.17, lazy 0.68, "
            "eager 5.16)");
  AutoEstimates e = measured(1000);
  e[AutoChoice::kLazy] = {};
  EXPECT_EQ(
      describe(decide_auto_strategy(e)),
      "lazy (unmeasured; predicted ms: precomputed-sah 0.18, refit 2.17, lazy ?, eager 5.16)");
}

TEST(AutoDecision, RecordingSmoothsConsecutiveFramesAndReplacesStaleCosts) {
  AutoEstimates e;
  const InnerEstimate& eager = e[AutoChoice::kEager];
  const InnerEstimate& precomputed = e[AutoChoice::kPrecomputed];
  record_auto_frame(e, AutoChoice::kEager, {1000, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 2e-3);
  EXPECT_EQ(eager.frames_measured, 1u);
  EXPECT_DOUBLE_EQ(*eager.prepare_ms, 4.0);
  EXPECT_EQ(eager.frames_idle, 0u);
  EXPECT_EQ(precomputed.frames_idle, kAutoNeverServed);
  EXPECT_EQ(e.rays, 1000u);

  record_auto_frame(e, AutoChoice::kEager, {2000, 2.0, 8.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 2e-3 + kAutoSmoothing * (1e-3 - 2e-3));
  EXPECT_DOUBLE_EQ(*eager.prepare_ms, 4.0 + kAutoSmoothing * (8.0 - 4.0));
  EXPECT_EQ(e.rays, 2000u);

  record_auto_frame(e, AutoChoice::kPrecomputed, {0, 0.0, 0.0});
  EXPECT_FALSE(precomputed.ms_per_ray) << "no rays, no cost per ray";
  EXPECT_EQ(precomputed.frames_measured, 0u);
  EXPECT_EQ(eager.frames_idle, 1u);
  EXPECT_EQ(e.rays, 0u);
  record_auto_frame(e, AutoChoice::kPrecomputed, {500, 1.0, 0.0});
  EXPECT_EQ(eager.frames_idle, 2u);

  // Eight times the rays (a larger image): every cost per ray becomes provisional, the idle
  // eager's and the serving precomputed's, whose new figure is taken whole rather than averaged
  // with the smaller image's.
  record_auto_frame(e, AutoChoice::kPrecomputed, {500, 1.0, 0.0});
  EXPECT_EQ(eager.frames_measured, 2u);
  EXPECT_EQ(precomputed.frames_measured, 2u);
  record_auto_frame(e, AutoChoice::kPrecomputed, {4000, 16.0, 0.5});
  EXPECT_EQ(eager.frames_measured, 1u);
  EXPECT_EQ(precomputed.frames_measured, 1u);
  EXPECT_DOUBLE_EQ(*precomputed.ms_per_ray, 4e-3);
  EXPECT_DOUBLE_EQ(*precomputed.prepare_ms, 0.5);
  // At the new size, frames average again.
  record_auto_frame(e, AutoChoice::kPrecomputed, {4000, 8.0, 0.5});
  EXPECT_DOUBLE_EQ(*precomputed.ms_per_ray, 4e-3 + kAutoSmoothing * (2e-3 - 4e-3));
  EXPECT_EQ(precomputed.frames_measured, 2u);

  // Back from idling: the new view's costs replace the old ones (here within
  // kAutoHiccupFactor of the prediction; the next test has a dearer one).
  const double expected = *predicted_ms_per_ray(e, AutoChoice::kEager);
  record_auto_frame(e, AutoChoice::kEager, {4000, 4000.0 * 1.5 * expected, 3.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 1.5 * expected);
  EXPECT_DOUBLE_EQ(*eager.prepare_ms, 3.0);
  EXPECT_EQ(precomputed.frames_idle, 1u);
}

TEST(AutoDecision, RecordingKeepsThePrepareOfOneBackFromIdlingThatCaughtUp) {
  AutoEstimates e;
  const InnerEstimate& refit = e[AutoChoice::kRefit];
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 0.3});
  record_auto_frame(e, AutoChoice::kPrecomputed, {1000, 1.0, 0.0});
  // Back from idling, a rebuild: the prepare figure stays, the rays' is taken.
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.2, 4.5, true});
  EXPECT_DOUBLE_EQ(*refit.prepare_ms, 0.3);
  EXPECT_DOUBLE_EQ(*refit.ms_per_ray, 1.2e-3);
  // What it cost beyond that figure is the price of its coming back.
  EXPECT_DOUBLE_EQ(refit.catch_up_ms, 4.2);
  // Frame after frame, a rebuild is part of the cost, and averaged in.
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 4.5, true});
  EXPECT_DOUBLE_EQ(*refit.prepare_ms, 0.3 + kAutoSmoothing * (4.5 - 0.3));
  EXPECT_DOUBLE_EQ(refit.catch_up_ms, 4.2);
  // Back from idling without a rebuild: the new figure replaces the old, and coming back cost
  // nothing extra.
  record_auto_frame(e, AutoChoice::kPrecomputed, {1000, 1.0, 0.0});
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 0.5});
  EXPECT_DOUBLE_EQ(*refit.prepare_ms, 0.5);
  EXPECT_DOUBLE_EQ(refit.catch_up_ms, 0.0);
  // With no figure yet, even one that caught up is taken: there is nothing better.
  AutoEstimates fresh;
  record_auto_frame(fresh, AutoChoice::kPrecomputed, {1000, 1.0, 0.0});
  record_auto_frame(fresh, AutoChoice::kRefit, {1000, 1.0, 4.5, true});
  EXPECT_DOUBLE_EQ(*fresh[AutoChoice::kRefit].prepare_ms, 4.5);
}

TEST(AutoDecision, RecordingSpreadsARebuildWhileServingOverTheFramesSinceTheLast) {
  AutoEstimates e;
  const InnerEstimate& refit = e[AutoChoice::kRefit];
  // Twenty frames of 0.1 ms refits, then one that rebuilds in 0.5: its 0.4 extra is spread
  // over the 21 frames since it served first.
  for (int frame = 0; frame < 20; ++frame)
    record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 0.1});
  ASSERT_DOUBLE_EQ(*refit.prepare_ms, 0.1);
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 0.5, true});
  const double spread = 0.1 + kAutoSmoothing * (0.4 / 21.0);
  EXPECT_DOUBLE_EQ(*refit.prepare_ms, spread);
  EXPECT_EQ(refit.frames_since_rebuild, 0u);
  // A second rebuild right after it counts whole: a strategy that rebuilds every frame pays
  // for every rebuild.
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 0.5, true});
  EXPECT_DOUBLE_EQ(*refit.prepare_ms, spread + kAutoSmoothing * (0.5 - spread));
  // Against a loser 5% dearer than its frames, the spread rebuild keeps refit serving (whole,
  // at the moving average's weight, it would have made refit the dearer).
  AutoEstimates close;
  for (const AutoChoice c : {AutoChoice::kLazy, AutoChoice::kEager}) {
    close[c].ms_per_ray = 2e-3;
    close[c].prepare_ms = 0.3;
    close[c].frames_idle = 1;
    close[c].frames_measured = 8;
  }
  for (int frame = 0; frame < 20; ++frame) {
    record_auto_frame(close, AutoChoice::kRefit, {1000, 1.0, 0.1});
    close[AutoChoice::kPrecomputed].ms_per_ray = 1.155e-3;
    close[AutoChoice::kPrecomputed].prepare_ms = 0.0;
    close[AutoChoice::kPrecomputed].frames_idle = 1;
    close[AutoChoice::kPrecomputed].frames_measured = 8;
  }
  record_auto_frame(close, AutoChoice::kRefit, {1000, 1.0, 0.5, true});
  EXPECT_EQ(decide_auto_strategy(close).choice, AutoChoice::kRefit);
}

TEST(AutoDecision, RecordingLeavesOutALoneFrameFarDearerThanTheAverage) {
  AutoEstimates e;
  const InnerEstimate& eager = e[AutoChoice::kEager];
  record_auto_frame(e, AutoChoice::kEager, {1000, 1.0, 4.0});
  record_auto_frame(e, AutoChoice::kEager, {1000, 1.0, 4.0});
  // A stalled frame: the cost per ray stays; the prepare, which may truly vary (a refit's
  // rebuild), is averaged in as ever.
  record_auto_frame(e, AutoChoice::kEager, {1000, 10.0, 8.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 1e-3);
  EXPECT_TRUE(eager.hiccup);
  EXPECT_EQ(eager.frames_measured, 2u);
  EXPECT_DOUBLE_EQ(*eager.prepare_ms, 4.0 + kAutoSmoothing * (8.0 - 4.0));
  // Back to normal: averaged in again.
  record_auto_frame(e, AutoChoice::kEager, {1000, 1.8, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 1e-3 + kAutoSmoothing * (1.8e-3 - 1e-3));
  EXPECT_FALSE(eager.hiccup);
  // Two in a row: the view has changed, and the second replaces the figure.
  const double before = *eager.ms_per_ray;
  record_auto_frame(e, AutoChoice::kEager, {1000, 5.0, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, before);
  record_auto_frame(e, AutoChoice::kEager, {1000, 6.0, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 6e-3);
  EXPECT_FALSE(eager.hiccup);
  // Back from idling, a frame dearer than predicted is left out once too, and the figure is the
  // prediction (its old one, scaled by refit's change while it idled: none here); a frame
  // cheaper than predicted, or the next dearer one, is taken whole.
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 1.0});
  record_auto_frame(e, AutoChoice::kEager, {1000, 60.0, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 6e-3);
  EXPECT_TRUE(eager.hiccup);
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 1.0});
  record_auto_frame(e, AutoChoice::kEager, {1000, 60.0, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 6e-2);
  record_auto_frame(e, AutoChoice::kRefit, {1000, 1.0, 1.0});
  record_auto_frame(e, AutoChoice::kEager, {1000, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(*eager.ms_per_ray, 2e-3);
}

TEST(AutoDecision, AnIdleStrategyFollowsTheCostOfTheOneThatTookOver) {
  AutoEstimates e;
  record_auto_frame(e, AutoChoice::kEager, {1000, 1.0, 5.0});        // 1e-3 ms per ray
  record_auto_frame(e, AutoChoice::kPrecomputed, {1000, 2.0, 0.0});  // 2e-3, taking over
  EXPECT_DOUBLE_EQ(*predicted_ms_per_ray(e, AutoChoice::kEager), 1e-3);
  // The view comes closer: precomputed's rays grow dearer, and eager's are predicted to.
  record_auto_frame(e, AutoChoice::kPrecomputed, {1000, 3.0, 0.0});
  const double now = 2e-3 + kAutoSmoothing * (3e-3 - 2e-3);
  EXPECT_DOUBLE_EQ(*predicted_ms_per_ray(e, AutoChoice::kPrecomputed), now);
  EXPECT_DOUBLE_EQ(*predicted_ms_per_ray(e, AutoChoice::kEager), 1e-3 * now / 2e-3);
  // Serving again, eager is its own measurement; precomputed now follows eager.
  record_auto_frame(e, AutoChoice::kEager, {1000, 2.0, 5.0});
  EXPECT_DOUBLE_EQ(*predicted_ms_per_ray(e, AutoChoice::kEager), 2e-3);
  EXPECT_DOUBLE_EQ(*predicted_ms_per_ray(e, AutoChoice::kPrecomputed), now);
  record_auto_frame(e, AutoChoice::kEager, {1000, 1.0, 5.0});
  const double eager_now = 2e-3 + kAutoSmoothing * (1e-3 - 2e-3);
  EXPECT_DOUBLE_EQ(*predicted_ms_per_ray(e, AutoChoice::kPrecomputed), now * eager_now / 2e-3);
  // A strategy never handed over from keeps its own figure.
  record_auto_frame(e, AutoChoice::kLazy, {0, 0.0, 1.0});
  EXPECT_FALSE(predicted_ms_per_ray(e, AutoChoice::kLazy));
}

// --- a simulated frame loop -----------------------------------------------------------------

/// The true costs of a frame, which the simulation measures exactly.
struct TrueFrame {
  std::size_t rays;
  AllCosts costs = kCosts;

  double frame_ms(AutoChoice c) const { return costs_of(costs, c).frame_ms(rays); }
  FrameMeasurement measure(AutoChoice c) const {
    return {rays, double(rays) * costs_of(costs, c).ms_per_ray, costs_of(costs, c).prepare_ms};
  }
  double best_ms() const {
    double best = frame_ms(kAutoChoices[0]);
    for (const AutoChoice c : kAutoChoices) best = std::min(best, frame_ms(c));
    return best;
  }
};

struct Playback {
  std::vector<AutoChoice> served;
  double cost_ms = 0.0;    ///< what the choices cost
  double oracle_ms = 0.0;  ///< what the best choice in every frame would have cost
};

/// Plays frames [first, last) of `frames` from `estimates` on, as AutoStrategy::prepare does.
Playback play(const std::vector<TrueFrame>& frames, AutoEstimates& estimates, std::size_t first,
              std::size_t last) {
  Playback p;
  for (std::size_t f = first; f < last; ++f) {
    const AutoChoice choice = choose_auto_strategy(estimates);
    p.served.push_back(choice);
    p.cost_ms += frames[f].frame_ms(choice);
    p.oracle_ms += frames[f].best_ms();
    record_auto_frame(estimates, choice, frames[f].measure(choice));
  }
  return p;
}

/// What serving `choice` in every frame would cost.
double fixed_ms(const std::vector<TrueFrame>& frames, AutoChoice choice) {
  double ms = 0.0;
  for (const TrueFrame& frame : frames) ms += frame.frame_ms(choice);
  return ms;
}

/// Frames served by another strategy than `winner` are re-measurements: never two in a row,
/// and each loser at most once per kAutoRemeasureFrames.
void expect_only_remeasurements(const std::vector<AutoChoice>& served, AutoChoice winner,
                                const char* phase) {
  std::size_t others = 0;
  for (std::size_t f = 0; f < served.size(); ++f) {
    if (served[f] == winner) continue;
    ++others;
    EXPECT_FALSE(f > 0 && served[f - 1] != winner) << phase << ": two in a row at " << f;
  }
  EXPECT_LE(others, (kAutoChoiceCount - 1) * (served.size() / kAutoRemeasureFrames + 1)) << phase;
}

TEST(AutoDecision, FrameLoopSwitchesWhenTheRayCountGrows) {
  // 200x200 then 800x800 rays, precomputed's and eager's ranges.
  constexpr std::size_t kPhase = 80;
  std::vector<TrueFrame> frames(kPhase, TrueFrame{40'000});
  frames.resize(2 * kPhase, TrueFrame{640'000});
  AutoEstimates estimates;
  const Playback explore = play(frames, estimates, 0, kAutoChoiceCount);
  EXPECT_EQ(explore.served, std::vector(kAutoChoices.begin(), kAutoChoices.end()));
  const Playback small = play(frames, estimates, kAutoChoiceCount, kPhase);
  expect_only_remeasurements(small.served, AutoChoice::kPrecomputed, "small");
  EXPECT_LE(small.cost_ms, 1.05 * small.oracle_ms);

  // The first large frame is still predicted from the small one's ray count; the next is not.
  const Playback large = play(frames, estimates, kPhase, 2 * kPhase);
  EXPECT_EQ(large.served[1], AutoChoice::kEager);
  expect_only_remeasurements(std::vector(large.served.begin() + 1, large.served.end()),
                             AutoChoice::kEager, "large");
  EXPECT_LE(large.cost_ms, 1.02 * large.oracle_ms);
}

TEST(AutoDecision, FrameLoopNoticesALoserBecomingCheaper) {
  // 300,000 rays, refit's range, until at frame kChange the view changes to one where the
  // precomputed trees trace at 1.2e-4 ms per ray: only a re-measurement can show it.
  constexpr std::size_t kChange = 60, kFrames = 140;
  std::vector<TrueFrame> frames(kFrames, TrueFrame{300'000});
  for (std::size_t f = kChange; f < kFrames; ++f) frames[f].costs[0].ms_per_ray = 1.2e-4;
  AutoEstimates estimates;
  play(frames, estimates, 0, kAutoChoiceCount);
  const Playback before = play(frames, estimates, kAutoChoiceCount, kChange);
  expect_only_remeasurements(before.served, AutoChoice::kRefit, "before");
  const Playback after = play(frames, estimates, kChange, kFrames);
  const auto switched =
      std::find(after.served.begin(), after.served.end(), AutoChoice::kPrecomputed);
  ASSERT_NE(switched, after.served.end());
  // Precomputed was 54 / 52.4 ms, a close call: re-measured within 17 frames.
  EXPECT_LE(std::size_t(switched - after.served.begin()), kAutoRemeasureFrames + 1);
  expect_only_remeasurements(std::vector(switched, after.served.end()), AutoChoice::kPrecomputed,
                             "after");
}

TEST(AutoDecision, FrameLoopRidesOutAStalledFrameAndFollowsARealChange) {
  // Roughly the hand at 200x200: the pair trees' 0.72 ms frame against refit's 1.05. At frame
  // kStall one frame of theirs is measured ten times as dear (a preempted thread); from
  // kChange on they truly cost three times as much.
  constexpr std::size_t kStall = 40, kChange = 120, kFrames = 160;
  constexpr AllCosts kHand = {{{0.0, 1.8e-5}, {0.25, 2.0e-5}, {0.12, 2.7e-5}, {0.46, 1.6e-5}}};
  std::vector<TrueFrame> frames(kFrames, TrueFrame{40'000, kHand});
  for (std::size_t f = kChange; f < kFrames; ++f) frames[f].costs[0].ms_per_ray *= 3.0;
  AutoEstimates estimates;
  play(frames, estimates, 0, kStall);
  FrameMeasurement stalled = frames[kStall].measure(AutoChoice::kPrecomputed);
  stalled.trace_ms *= 10.0;
  ASSERT_EQ(choose_auto_strategy(estimates), AutoChoice::kPrecomputed);
  record_auto_frame(estimates, AutoChoice::kPrecomputed, stalled);
  const Playback after_stall = play(frames, estimates, kStall + 1, kChange);
  expect_only_remeasurements(after_stall.served, AutoChoice::kPrecomputed, "after the stall");
  EXPECT_LE(after_stall.cost_ms, 1.02 * after_stall.oracle_ms);
  // The real change shows in two of its frames (a re-measurement may come between them), and
  // refit takes over.
  const Playback changed = play(frames, estimates, kChange, kFrames);
  expect_only_remeasurements(std::vector(changed.served.begin() + 4, changed.served.end()),
                             AutoChoice::kRefit, "after the change");
  EXPECT_LE(changed.cost_ms, 1.1 * changed.oracle_ms);
}

TEST(AutoDecision, FrameLoopFollowsAFlyThroughBetterThanAnyFixedStrategy) {
  // 640,000 rays a frame while the camera flies in from afar: at first nearly every ray misses
  // the mesh and costs 1/100 of what it costs once the mesh fills the frame. Prepare costs stay
  // put. Precomputed wins from afar, eager close up, lazy and refit in between.
  constexpr std::size_t kFrames = 240;
  std::vector<TrueFrame> frames;
  for (std::size_t f = 0; f < kFrames; ++f) {
    TrueFrame frame{640'000};
    const double closeness = std::pow(100.0, double(f) / double(kFrames - 1)) / 100.0;
    for (Costs& c : frame.costs) c.ms_per_ray *= closeness;
    frames.push_back(frame);
  }
  AutoEstimates estimates;
  const Playback fly = play(frames, estimates, 0, kFrames);
  EXPECT_LE(fly.cost_ms, 1.05 * fly.oracle_ms);
  for (const AutoChoice c : kAutoChoices)
    EXPECT_LT(fly.cost_ms, fixed_ms(frames, c)) << auto_choice_name(c);
  EXPECT_EQ(fly.served[kAutoChoiceCount + 2], AutoChoice::kPrecomputed);
  // Close up, eager and refit (2% apart) take most frames. (Two strategies that close may take
  // turns: the moving averages lag a view that keeps changing, so the idle one looks a little
  // cheaper than the one serving. Either costs about the same.)
  const auto close_up = std::count(fly.served.end() - 20, fly.served.end(), AutoChoice::kEager) +
                        std::count(fly.served.end() - 20, fly.served.end(), AutoChoice::kRefit);
  EXPECT_GE(close_up, 16);
}

}  // namespace
}  // namespace bihrt
