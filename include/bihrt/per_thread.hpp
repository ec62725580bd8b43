// PerThread: a value per thread, each on a cache line of its own, and StripedTally, a sum kept
// that way, for the tallies that many threads add to at once. A line that two cores write in
// turn moves between them on every write, which costs more than the adding (a quarter of the
// lazy tree's node build, when both cores counted its nodes on one line).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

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

/// A sum that many threads add to, a cache line per thread (PerThread).
class StripedTally {
 public:
  void add(std::uint64_t amount) { stripes_.mine().fetch_add(amount, std::memory_order_relaxed); }
  std::uint64_t total() const {
    std::uint64_t sum = 0;
    stripes_.for_each([&](const auto& stripe) { sum += stripe.load(std::memory_order_relaxed); });
    return sum;
  }
  void clear() {
    stripes_.for_each([](auto& stripe) { stripe.store(0, std::memory_order_relaxed); });
  }
  /// The sum, leaving the tally at zero (between frames, when no thread adds).
  std::uint64_t take() {
    const std::uint64_t sum = total();
    clear();
    return sum;
  }

 private:
  PerThread<std::atomic<std::uint64_t>> stripes_;
};

}  // namespace bihrt
