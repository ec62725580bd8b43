#include "bihrt/per_thread.hpp"

#include <atomic>

namespace bihrt {

std::size_t this_thread_number() {
  static std::atomic<std::size_t> threads{0};
  thread_local const std::size_t mine = threads.fetch_add(1, std::memory_order_relaxed);
  return mine;
}

}  // namespace bihrt
