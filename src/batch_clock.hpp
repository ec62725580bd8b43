// BatchClock: the clock that auto times each batch call with, twice per tile.
//
// steady_clock costs 25 ns a read in a virtual machine (kvm-clock), and two reads per batch
// were 2.5% of a 0.55 ms frame of the doll at 200x200 (169 tiles). The CPU's time-stamp counter
// reads in about 10 ns; where it runs at a constant rate (an invariant TSC, which CPUID reports)
// the clock counts its ticks, and turns them into nanoseconds at the rate measured against
// steady_clock since the clock was made: a span that grows with every frame, so the rate is
// as exact as steady_clock over it. Elsewhere (another architecture, or a TSC that may stop or
// change speed) a tick is a steady_clock nanosecond. A frame's span from its first batch to its
// last takes ticks of different cores, whose counters run in step where they are invariant
// (as the kernel checks at boot); a core out of step would skew auto's figures, never a hit.
#pragma once

#include <chrono>
#include <cstdint>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <x86intrin.h>
#define BIHRT_BATCH_CLOCK_TSC 1
#endif

namespace bihrt {

class BatchClock {
 public:
  BatchClock() : counts_tsc_(has_invariant_tsc()), start_ns_(steady_ns()), start_ticks_(ticks()) {}

  std::int64_t ticks() const {
#ifdef BIHRT_BATCH_CLOCK_TSC
    if (counts_tsc_) return std::int64_t(__rdtsc());
#endif
    return steady_ns();
  }

  /// Nanoseconds per tick, as measured from the clock's making until now.
  double ns_per_tick() const {
    if (!counts_tsc_) return 1.0;
    const std::int64_t ns = steady_ns() - start_ns_;
    const std::int64_t ticks_since = ticks() - start_ticks_;
    return ns > 0 && ticks_since > 0 ? double(ns) / double(ticks_since) : 1.0;
  }

  /// Whether ticks are the time-stamp counter's (else steady_clock's nanoseconds).
  bool counts_tsc() const {
    return counts_tsc_;
  }

 private:
  static std::int64_t steady_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  static bool has_invariant_tsc() {
#ifdef BIHRT_BATCH_CLOCK_TSC
    // CPUID 0x80000007, EDX bit 8: the TSC runs at a constant rate in every power state.
    unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
    return __get_cpuid(0x80000007u, &eax, &ebx, &ecx, &edx) && ((edx >> 8) & 1u) != 0;
#else
    return false;
#endif
  }

  bool counts_tsc_;
  std::int64_t start_ns_;
  std::int64_t start_ticks_;
};

}  // namespace bihrt
