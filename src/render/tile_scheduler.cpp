#include "bihrt/render/tile_scheduler.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace bihrt {

namespace {

unsigned resolve_threads(unsigned threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

class TbbScheduler final : public TileScheduler {
 public:
  // On every thread the arena the caller is in (the strategies' own parallel builds run there
  // too), so that its workers need not move to another arena and back between a frame's
  // prepare and its tiles: that move cost a small frame 5-15% of its time (the hand at 200x200:
  // refit 880 fps in an arena of its own, 950 in the caller's). On fewer, an arena of that size.
  explicit TbbScheduler(unsigned threads) {
    const int count = static_cast<int>(resolve_threads(threads));
    if (count != tbb::this_task_arena::max_concurrency()) arena_.emplace(count);
  }

  std::size_t slot_count() const override {
    return static_cast<std::size_t>(arena_ ? arena_->max_concurrency()
                                           : tbb::this_task_arena::max_concurrency());
  }

  void run(std::size_t tile_count, TileFunction function, void* context) override {
    const auto tiles = [&] {
      // Grain size 1: tiles are already coarse (hundreds of rays), and the work per tile varies
      // a lot (sky tiles are cheap), so finer stealing balances better.
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tile_count, 1),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          const auto slot = static_cast<std::size_t>(
                              tbb::this_task_arena::current_thread_index());
                          for (std::size_t tile = range.begin(); tile != range.end(); ++tile)
                            function(context, tile, slot);
                        });
    };
    if (arena_)
      arena_->execute(tiles);
    else
      tiles();
  }

 private:
  std::optional<tbb::task_arena> arena_;
};

// Workers sleep on a condition variable between runs; within a run every thread, the caller
// included, takes the next tile from one atomic counter until none is left.
class ThreadPoolScheduler final : public TileScheduler {
 public:
  explicit ThreadPoolScheduler(unsigned threads) {
    const unsigned count = resolve_threads(threads);
    for (unsigned slot = 1; slot < count; ++slot)
      workers_.emplace_back([this, slot] { work(slot); });
  }

  ~ThreadPoolScheduler() override {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& worker : workers_) worker.join();
  }

  std::size_t slot_count() const override { return workers_.size() + 1; }

  void run(std::size_t tile_count, TileFunction function, void* context) override {
    {
      std::lock_guard lock(mutex_);
      function_ = function;
      context_ = context;
      tile_count_ = tile_count;
      next_tile_.store(0, std::memory_order_relaxed);
      busy_workers_ = workers_.size();
      ++generation_;
    }
    wake_.notify_all();
    take_tiles(0);
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return busy_workers_ == 0; });
  }

 private:
  void take_tiles(std::size_t slot) {
    for (;;) {
      const std::size_t tile = next_tile_.fetch_add(1, std::memory_order_relaxed);
      if (tile >= tile_count_) return;
      function_(context_, tile, slot);
    }
  }

  void work(std::size_t slot) {
    std::size_t seen = 0;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
        if (stopping_) return;
        seen = generation_;
      }
      // The job fields were written under the mutex this thread has just released, so they
      // are visible here and stay fixed until every worker has reported done.
      take_tiles(slot);
      {
        std::lock_guard lock(mutex_);
        --busy_workers_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::size_t generation_ = 0;
  std::size_t busy_workers_ = 0;
  bool stopping_ = false;
  TileFunction function_ = nullptr;
  void* context_ = nullptr;
  std::size_t tile_count_ = 0;
  std::atomic<std::size_t> next_tile_{0};
};

}  // namespace

std::unique_ptr<TileScheduler> make_tile_scheduler(SchedulerKind kind, unsigned threads) {
  if (kind == SchedulerKind::thread_pool) return std::make_unique<ThreadPoolScheduler>(threads);
  return std::make_unique<TbbScheduler>(threads);
}

std::string_view scheduler_name(SchedulerKind kind) {
  return kind == SchedulerKind::thread_pool ? "threads" : "tbb";
}

}  // namespace bihrt
