// The process's place among the ranks of `mpirun -np R oanet …`: MPI starts only when a launcher
// started this process (Open MPI's or a PMI environment), so a plain `oanet` never touches MPI and
// a build without MPI (-DOANET_MPI=OFF) runs everything but multi-rank jobs.
//
// main() calls start_ranks() first and end_ranks() last; the commands use world().
#pragma once
#include <cstdint>
#include <string>

#include "host/parallel/communicator.h"

namespace oanet::cli {

using parallel::Communicator;
using parallel::RankOptions;

// Whether the environment shows an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK).
bool launched_by_mpi();
// Whether this build can run ranks (-DOANET_MPI).
bool mpi_built();

// Initializes MPI under a launcher (an oanet::Error when this build has no MPI); otherwise nothing.
void start_ranks();
// The ranks: MPI_COMM_WORLD after start_ranks() under a launcher, else a SingleRank.
Communicator& world();
// Sets the reduction and the timeout of world() (the --reduction and --rank-timeout options).
void configure_ranks(const RankOptions& options);
// The ranks of `train` and `bench train-parallel`: world() configured with |options| and the
// --reduction name |reduction|; a UsageError naming |command| and |batch_option| when the global
// batch |batch| does not split into equal shards.
Communicator& ranks_for(const std::string& command, RankOptions options,
                        const std::string& reduction, std::int64_t batch,
                        const std::string& batch_option);

// The end of main(): with MPI, MPI_Finalize after success or a stop by a signal (128 + it); after
// a failure with more than one rank, MPI_Abort, so that no rank waits for this one forever.
// Returns |exit_code|.
int end_ranks(int exit_code);

}  // namespace oanet::cli
