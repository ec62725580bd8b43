#include "mpi/mpi_ranks.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"

namespace bihrt::cli {

namespace {

// Apart from the collective calls, each exchange has a tag of its own, so that a progress
// report is never taken for an error message.
constexpr int kProgressTag = 1;
constexpr int kErrorTag = 2;
constexpr int kFailedTag = 3;

// How often a rank that waits for the others looks again. OpenMPI's blocking calls spin on a
// core while they wait; a rank that finished its frames early would take that core from a rank
// still rendering on the same machine, so it sleeps between looks instead.
constexpr auto kIdlePoll = std::chrono::milliseconds(2);

int checked_count(std::size_t size) {
  // The largest exchange is an 8192x8192 RGB image, 201 MB.
  assert(size <= std::size_t(INT_MAX));
  return static_cast<int>(size);
}

// MPI's default error handler aborts every rank on any error of MPI's own (a lost connection, a
// dead rank), so its calls need no checking here: they return only when they succeeded.
class MpiRanks final : public Ranks {
 public:
  MpiRanks(int& argc, char**& argv) {
    // Only the main thread calls MPI, between frames; the rendering threads never do.
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &count_);
    MPI_Comm machine = MPI_COMM_NULL;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &machine);
    MPI_Comm_size(machine, &count_on_this_machine_);
    MPI_Comm_free(&machine);
    reported_.resize(std::size_t(count_), 0);
  }
  ~MpiRanks() override {
    receive_unread_failure_notices();
    MPI_Finalize();
  }
  MpiRanks(const MpiRanks&) = delete;
  MpiRanks& operator=(const MpiRanks&) = delete;

  int rank() const override { return rank_; }
  int count() const override { return count_; }
  int count_on_this_machine() const override { return count_on_this_machine_; }

  void agree(const std::function<void()>& step) override {
    std::optional<std::string> failure;
    try {
      step();
    } catch (const UserError& error) {
      failure = error.what();
      tell_others_of_failure();
    }
    wait_idly_for_all();
    int first_failed = failure ? rank_ : count_;
    MPI_Allreduce(MPI_IN_PLACE, &first_failed, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first_failed == count_) return;
    std::string message = failure.value_or("");
    if (first_failed != 0 && rank_ == first_failed) send_text(message, 0, kErrorTag);
    if (first_failed != 0 && rank_ == 0) message = receive_text(first_failed, kErrorTag);
    throw UserError(message);
  }

  bool another_rank_failed() override {
    int arrived = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, kFailedTag, MPI_COMM_WORLD, &arrived, MPI_STATUS_IGNORE);
    return arrived != 0;
  }

  void or_into_root(std::span<std::byte> bytes) override {
    reduce_into_root(bytes.data(), checked_count(bytes.size()), MPI_BYTE, MPI_BOR);
  }
  void sum_into_root(std::span<double> values) override {
    reduce_into_root(values.data(), checked_count(values.size()), MPI_DOUBLE, MPI_SUM);
  }
  void max_into_root(std::span<double> values) override {
    reduce_into_root(values.data(), checked_count(values.size()), MPI_DOUBLE, MPI_MAX);
  }

  void report_progress(std::size_t done, bool finished) override {
    if (report_in_flight_) {
      int delivered = 0;
      MPI_Test(&report_request_, &delivered, MPI_STATUS_IGNORE);
      if (!delivered && !finished) return;
      if (!delivered) MPI_Wait(&report_request_, MPI_STATUS_IGNORE);
      report_in_flight_ = false;
    }
    report_ = {static_cast<unsigned long long>(done), finished ? 1ULL : 0ULL};
    if (finished) {
      MPI_Send(report_.data(), 2, MPI_UNSIGNED_LONG_LONG, 0, kProgressTag, MPI_COMM_WORLD);
      return;
    }
    MPI_Isend(report_.data(), 2, MPI_UNSIGNED_LONG_LONG, 0, kProgressTag, MPI_COMM_WORLD,
              &report_request_);
    report_in_flight_ = true;
  }

  std::size_t collect_progress(bool until_finished) override {
    std::size_t added = 0;
    for (;;) {
      MPI_Status status;
      int arrived = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, kProgressTag, MPI_COMM_WORLD, &arrived, &status);
      if (!arrived && until_finished && finished_ranks_ < count_ - 1) {
        std::this_thread::sleep_for(kIdlePoll);
        continue;
      }
      if (!arrived) break;
      std::array<unsigned long long, 2> report{};
      MPI_Recv(report.data(), 2, MPI_UNSIGNED_LONG_LONG, status.MPI_SOURCE, kProgressTag,
               MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      std::size_t& known = reported_[std::size_t(status.MPI_SOURCE)];
      added += std::size_t(report[0]) - known;
      known = std::size_t(report[0]);
      if (report[1] != 0) ++finished_ranks_;
    }
    if (until_finished) {
      // Ready for the next shared count.
      std::fill(reported_.begin(), reported_.end(), 0);
      finished_ranks_ = 0;
    }
    return added;
  }

  [[noreturn]] void abort_all(int exit_code) override {
    MPI_Abort(MPI_COMM_WORLD, exit_code);
    std::abort();  // MPI_Abort does not return; this tells the compiler so.
  }

 private:
  void reduce_into_root(void* data, int count, MPI_Datatype type, MPI_Op op) {
    MPI_Reduce(rank_ == 0 ? MPI_IN_PLACE : data, data, count, type, op, 0, MPI_COMM_WORLD);
  }

  // An empty message to every other rank, for another_rank_failed(); sent once, since the
  // failure ends the run.
  void tell_others_of_failure() {
    if (!failure_notices_.empty()) return;
    failure_notices_.resize(std::size_t(count_ - 1), MPI_REQUEST_NULL);
    std::size_t notice = 0;
    for (int other = 0; other < count_; ++other)
      if (other != rank_)
        MPI_Isend(nullptr, 0, MPI_INT, other, kFailedTag, MPI_COMM_WORLD,
                  &failure_notices_[notice++]);
  }

  // MPI_Finalize wants every message received: each rank takes in the notices of every rank
  // that failed but itself, however far it got before they came.
  void receive_unread_failure_notices() {
    const int told = failure_notices_.empty() ? 0 : 1;
    int failed_ranks = 0;
    MPI_Allreduce(&told, &failed_ranks, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    for (int notice = 0; notice < failed_ranks - told; ++notice)
      MPI_Recv(nullptr, 0, MPI_INT, MPI_ANY_SOURCE, kFailedTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    MPI_Waitall(int(failure_notices_.size()), failure_notices_.data(), MPI_STATUSES_IGNORE);
  }

  void wait_idly_for_all() {
    MPI_Request request = MPI_REQUEST_NULL;
    MPI_Ibarrier(MPI_COMM_WORLD, &request);
    for (int done = 0;;) {
      MPI_Test(&request, &done, MPI_STATUS_IGNORE);
      if (done) return;
      std::this_thread::sleep_for(kIdlePoll);
    }
  }

  static void send_text(const std::string& text, int to, int tag) {
    MPI_Send(text.data(), checked_count(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
  }

  static std::string receive_text(int from, int tag) {
    MPI_Status status;
    MPI_Probe(from, tag, MPI_COMM_WORLD, &status);
    int size = 0;
    MPI_Get_count(&status, MPI_CHAR, &size);
    std::string text(std::size_t(size), '\0');
    MPI_Recv(text.data(), size, MPI_CHAR, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return text;
  }

  int rank_ = 0;
  int count_ = 1;
  int count_on_this_machine_ = 1;
  // A rank's report, kept until MPI has sent it: {items done, finished}.
  std::array<unsigned long long, 2> report_{};
  MPI_Request report_request_ = MPI_REQUEST_NULL;
  bool report_in_flight_ = false;
  std::vector<MPI_Request> failure_notices_;  // sent by this rank, if it failed
  // Rank 0's tally of the others' reports.
  std::vector<std::size_t> reported_;
  int finished_ranks_ = 0;
};

}  // namespace

std::unique_ptr<Ranks> start_mpi_ranks(int& argc, char**& argv) {
  return std::make_unique<MpiRanks>(argc, argv);
}

}  // namespace bihrt::cli
