// TileScheduler: runs "for every tile, in parallel" for the renderer, on oneTBB or on a small
// pool of std::threads of our own.
//
// Each call of the tile function also gets a worker slot in [0, slot_count()): no two tiles run
// at the same time in one slot, so the renderer keeps one scratch buffer per slot, allocated
// once, instead of allocating per tile or per frame.
#pragma once

#include <cstddef>
#include <memory>
#include <string_view>

namespace bihrt {

enum class SchedulerKind {
  tbb,          ///< tbb::parallel_for inside a task_arena of the requested size
  thread_pool,  ///< our own threads taking tiles from a shared atomic counter
};

class TileScheduler {
 public:
  using TileFunction = void (*)(void* context, std::size_t tile, std::size_t slot);

  virtual ~TileScheduler() = default;

  /// The number of distinct worker slots run() may pass.
  virtual std::size_t slot_count() const = 0;

  /// Calls function(context, tile, slot) once for each tile in [0, tile_count) and returns when
  /// all calls have returned. Not reentrant: one run() at a time.
  virtual void run(std::size_t tile_count, TileFunction function, void* context) = 0;

  /// run() with a callable taking (tile, slot); no allocation, the callable stays the caller's.
  template <class F>
  void for_each_tile(std::size_t tile_count, F& body) {
    run(
        tile_count,
        [](void* context, std::size_t tile, std::size_t slot) {
          (*static_cast<F*>(context))(tile, slot);
        },
        &body);
  }
};

/// A scheduler on `threads` threads (0: one per hardware thread), the calling thread included.
std::unique_ptr<TileScheduler> make_tile_scheduler(SchedulerKind kind, unsigned threads = 0);

std::string_view scheduler_name(SchedulerKind kind);

}  // namespace bihrt
