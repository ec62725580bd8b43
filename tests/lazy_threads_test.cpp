// The lazy tree with many threads tracing at once: every thread must see the hits a
// single-threaded eager tree gives, frame after frame. Also built with ThreadSanitizer by
// `make test` (the BIHRT_SANITIZE=thread build), which checks the node state machine of
// lazy_bih.hpp for data races.
//
// Races are made to happen rather than hoped for: the threads wait at a latch until all are
// running and then go for the same unbuilt nodes at once, on many fresh trees (one per trial);
// the mesh is far above parallel_threshold, so prepare() builds the top of each tree in TBB
// tasks on several worker threads, and the rays' threads then read what those tasks wrote.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <latch>
#include <thread>
#include <vector>

#include "bihrt/bih/bih_strategies.hpp"
#include "test_scenes.hpp"

// TBB's workers read the stack of the thread that spawned their tasks, which the sanitizer
// sees as racing with that thread's later use of the same stack unless it can recall the
// worker's side, in TBB's code, and match it to tests/tsan.supp: keep the longest history.
#if defined(__SANITIZE_THREAD__)
extern "C" const char* __tsan_default_options() {
  return "history_size=7";
}
#endif

namespace bihrt {
namespace {

TEST(LazyThreads, ThreadsStartedTogetherOnFreshTreesSeeTheEagerHits) {
  tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 4);
  // More threads than the tree's per-thread stripes (PerThread's 16), so that some share a
  // stripe of cut slots and of tallies, as they do on larger machines.
  constexpr int kThreads = 20;
  constexpr int kTrials = 8;
  const Animation soup = test::make_triangle_soup(6000, 4, 0.3f, 99);
  BihConfig config;
  // Several levels of nodes over the threshold: prepare() builds the top of the tree in TBB tasks.
  config.parallel_threshold = 700;
  // Small leaves, so that the threads race for many nodes below the top.
  config.max_leaf_size = 4;
  ASSERT_GT(soup.triangle_count(), 4 * config.parallel_threshold);
  config.cuts.min_rays_per_triangle = 0;  // eager's tree cut in every frame, as the lazy one is
  EagerStrategy eager(soup, config);      // the lazy tree expands to eager's, cuts included
  LazyStrategy lazy(soup, config);
  for (int trial = 0; trial < kTrials; ++trial) {
    const float time = 3.0f * float(trial) / float(kTrials);
    {
      // The reference is built on this thread alone: its parallel build is not under test, and
      // ThreadSanitizer cannot see TBB's hand-over of its tasks (tests/tsan.supp).
      const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
      eager.prepare(time);
    }
    lazy.prepare(time);
    const auto rays = test::make_test_rays(soup, time, 300, std::uint32_t(trial));
    std::vector<Hit> expected(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) expected[i] = eager.intersect(rays[i]);

    // Even threads trace the rays in the same order, so that they collide on every unbuilt
    // node the first rays reach; odd ones start elsewhere and meet the others from another
    // direction.
    std::vector<int> mismatches(kThreads, 0);
    std::latch start(kThreads);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        start.arrive_and_wait();
        const std::size_t offset = t % 2 == 0 ? 0 : std::size_t(t) * rays.size() / kThreads;
        for (std::size_t n = 0; n < rays.size(); ++n) {
          const std::size_t i = (n + offset) % rays.size();
          const Hit got = lazy.intersect(rays[i]);
          if (got.prim != expected[i].prim || got.t != expected[i].t || got.u != expected[i].u ||
              got.v != expected[i].v)
            ++mismatches[t];
          if (lazy.occluded(rays[i]) != expected[i].found()) ++mismatches[t];
        }
      });
    for (auto& thread : threads) thread.join();
    for (int t = 0; t < kThreads; ++t)
      EXPECT_EQ(mismatches[t], 0) << "thread " << t << " trial " << trial << " T=" << time;
    // Each node is built once, however many threads reached it.
    lazy.tree().build_all();
    EXPECT_EQ(lazy.frame_counters().nodes_built, eager.tree().node_count) << "trial " << trial;
    if (HasFailure()) break;
  }
}

}  // namespace
}  // namespace bihrt
