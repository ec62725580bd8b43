// Ranks: the processes that share one command's work, and the few exchanges `bihrt render`
// needs among them. One process by default; started by mpirun (or another MPI launcher) in a
// build with MPI (BIHRT_WITH_MPI), the ranks of the MPI job (mpi/mpi_ranks.cpp, the only file
// that sees MPI). Every rank runs the same command line and makes the same calls in the same
// order; the collective calls (agree, the *_into_root reductions) return only once every rank
// has made them.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

namespace bihrt::cli {

class Ranks {
 public:
  virtual ~Ranks() = default;

  /// This process's rank, 0 to count() - 1.
  virtual int rank() const = 0;
  virtual int count() const = 0;
  /// How many ranks run on this rank's machine, this one included: they share its cores.
  virtual int count_on_this_machine() const = 0;
  /// Rank 0 prints, draws the progress bar and writes what is written once.
  bool is_root() const { return rank() == 0; }

  /// Runs `step` on every rank; when it throws a UserError on any rank, every rank throws one,
  /// once all have finished `step`, with the message of the lowest failing rank for rank 0 to
  /// print. So a mistake that only one rank meets (a file missing on its machine, a frame it
  /// cannot write) stops them all, and none is left waiting for the others.
  virtual void agree(const std::function<void()>& step) = 0;
  /// Whether another rank has failed in the agree() step being run: this one can stop its
  /// share then, rather than finish it for nothing, and agree() throws the failure.
  virtual bool another_rank_failed() = 0;

  /// Rank 0's `bytes` become the bytewise OR of every rank's; the others' stay as they are.
  virtual void or_into_root(std::span<std::byte> bytes) = 0;
  /// Rank 0's `values` become the sums, or the largest, of every rank's.
  virtual void sum_into_root(std::span<double> values) = 0;
  virtual void max_into_root(std::span<double> values) = 0;

  /// On a rank other than 0: tells rank 0 that this rank has done `done` items in all, and
  /// with `finished` that it will tell no more. Only `finished` may wait (for rank 0 to take it);
  /// an update while the last is still on its way is dropped, the next one carries its count.
  virtual void report_progress(std::size_t done, bool finished) = 0;
  /// On rank 0: how many more items the other ranks have reported since the last call; with
  /// `until_finished`, once every other rank has reported `finished`.
  virtual std::size_t collect_progress(bool until_finished) = 0;

  /// Ends every rank's process with `exit_code`: for an internal error on one rank, after
  /// which the others would wait for it forever.
  [[noreturn]] virtual void abort_all(int exit_code) = 0;
};

/// The processes of this run, for as long as it lives: main() holds one from its first line,
/// since MPI takes its own arguments out of argv and must be started before anything else.
class RanksScope {
 public:
  RanksScope(int& argc, char**& argv);
  ~RanksScope();
  RanksScope(const RanksScope&) = delete;
  RanksScope& operator=(const RanksScope&) = delete;

 private:
  std::unique_ptr<Ranks> ranks_;
};

/// The ranks of the living RanksScope; one process when there is none.
Ranks& ranks();

/// Why this build cannot serve the launch it was started in, if it cannot: one without MPI
/// started by mpirun as one of several processes would render every frame in each of them,
/// over each other's files.
std::optional<std::string> launch_refusal();

/// Whether this process prints the messages every rank would print alike: rank 0 of the
/// launch (from the launcher's environment, so also where MPI was not started).
bool prints_for_all_ranks();

}  // namespace bihrt::cli
