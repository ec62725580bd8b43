// PerThread: a value per thread, each on a cache line of its own, for the tallies that many
// threads add to at once. A line that two cores write in turn moves between them on every
// write, which costs more than the adding (a quarter of the lazy tree's node build, when both
// cores counted its nodes on one line).
#pragma once

#include <array>
#include <cstddef>

namespace bihrt {

/// A small number for the calling thread: 0, 1, 2, ... in the order threads first ask.
std::size_t this_thread_number();

/// kSlots values of T, each on a cache line of its own. A thread uses slot
/// this_thread_number() % kSlots, so threads share one only beyond kSlots of them: T must take
/// concurrent updates (atomics), and readers combine the slots (for_each).
template <class T, std::size_t kSlots = 16>
class PerThread {
 public:
  T& mine() { return slots_[this_thread_number() % kSlots].value; }

  template <class Fn>
  void for_each(Fn&& fn) {
    for (Slot& slot : slots_) fn(slot.value);
  }
  template <class Fn>
  void for_each(Fn&& fn) const {
    for (const Slot& slot : slots_) fn(slot.value);
  }

 private:
  struct alignas(64) Slot {
    T value;
  };
  std::array<Slot, kSlots> slots_{};
};

}  // namespace bihrt
