#include "ranks.hpp"

#include <cstdlib>
#include <utility>

#if BIHRT_WITH_MPI
#include "mpi/mpi_ranks.hpp"
#endif

namespace bihrt::cli {

namespace {

// What a launcher told this process in its environment: OpenMPI's mpirun sets OMPI_COMM_WORLD_*,
// MPICH's and Intel MPI's (Hydra) PMI_*.
struct Launch {
  bool by_launcher = false;
  int rank = 0;
  int count = 1;
};

int environment_int(const char* name, int fallback) {
  const char* text = std::getenv(name);
  if (text == nullptr) return fallback;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  return end != text && *end == '\0' && value >= 0 && value < (1L << 30) ? int(value) : fallback;
}

Launch launch_from_environment() {
  for (const auto& [size_name, rank_name] :
       {std::pair{"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"},
        std::pair{"PMI_SIZE", "PMI_RANK"}}) {
    if (std::getenv(size_name) == nullptr) continue;
    return Launch{true, environment_int(rank_name, 0), environment_int(size_name, 1)};
  }
  return {};
}

class OneProcess final : public Ranks {
 public:
  int rank() const override { return 0; }
  int count() const override { return 1; }
  int count_on_this_machine() const override { return 1; }
  void agree(const std::function<void()>& step) override { step(); }
  bool another_rank_failed() override { return false; }
  void or_into_root(std::span<std::byte>) override {}
  void sum_into_root(std::span<double>) override {}
  void max_into_root(std::span<double>) override {}
  void report_progress(std::size_t, bool) override {}
  std::size_t collect_progress(bool) override { return 0; }
  [[noreturn]] void abort_all(int exit_code) override { std::exit(exit_code); }
};

OneProcess one_process;
Ranks* scoped_ranks = nullptr;

std::unique_ptr<Ranks> start_ranks([[maybe_unused]] int& argc, [[maybe_unused]] char**& argv) {
  // Only under a launcher: MPI_Init without one (a singleton) takes 0.55 s on this machine,
  // which every plain run of every command would pay for nothing.
#if BIHRT_WITH_MPI
  if (launch_from_environment().by_launcher) return start_mpi_ranks(argc, argv);
#endif
  return std::make_unique<OneProcess>();
}

}  // namespace

RanksScope::RanksScope(int& argc, char**& argv) : ranks_(start_ranks(argc, argv)) {
  scoped_ranks = ranks_.get();
}

RanksScope::~RanksScope() {
  scoped_ranks = nullptr;
}

Ranks& ranks() {
  return scoped_ranks != nullptr ? *scoped_ranks : one_process;
}

std::optional<std::string> launch_refusal() {
  const Launch launch = launch_from_environment();
  if (launch.count <= 1 || ranks().count() == launch.count) return std::nullopt;
  return "started as one of " + std::to_string(launch.count) +
         " processes, but this bihrt was built without MPI (BIHRT_WITH_MPI=OFF, or no "
         "libopenmpi-dev when it was configured), so each would render the whole job over the "
         "others' files; run it as one process, or rebuild it with MPI";
}

bool prints_for_all_ranks() {
  return ranks().is_root() && launch_from_environment().rank == 0;
}

}  // namespace bihrt::cli
