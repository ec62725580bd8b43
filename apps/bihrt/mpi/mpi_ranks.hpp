// The ranks of an MPI job over MPI_COMM_WORLD, for a bihrt started by mpirun. Built only with
// BIHRT_WITH_MPI; mpi_ranks.cpp is the one file that includes mpi.h.
#pragma once

#include <memory>

#include "ranks.hpp"

namespace bihrt::cli {

/// Starts MPI (MPI_Init takes its own arguments out of argv); the Ranks finalises it when
/// destroyed.
std::unique_ptr<Ranks> start_mpi_ranks(int& argc, char**& argv);

}  // namespace bihrt::cli
