// A failed check fails the benchmark program, not only its report line.
//
// Google Benchmark's State::SkipWithError() marks a run as errored and stops it, but the program
// still exits 0, so under ctest (each *_bench runs once as a smoke test) a benchmark whose
// checked result was wrong passed. Every check goes through fail_check(), and main() returns
// checked_exit_code(): 1 when any check failed.
#pragma once

#include <benchmark/benchmark.h>

#include <atomic>
#include <string>

namespace bihrt::bench {

inline std::atomic<int>& failed_checks() {
  static std::atomic<int> count{0};
  return count;
}

/// Records the failure, then stops the run as SkipWithError() does, with `why` as its message.
inline void fail_check(benchmark::State& state, const std::string& why) {
  failed_checks().fetch_add(1, std::memory_order_relaxed);
  state.SkipWithError(why.c_str());
}

/// What main() returns after RunSpecifiedBenchmarks().
inline int checked_exit_code() {
  return failed_checks().load(std::memory_order_relaxed) == 0 ? 0 : 1;
}

/// The main() of a benchmark program whose benchmarks `register_all` registers at run time:
/// an argument Google Benchmark does not know is an error, and a failed check fails the run.
inline int run_registered_benchmarks(int argc, char** argv, void (*register_all)()) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return checked_exit_code();
}

}  // namespace bihrt::bench
