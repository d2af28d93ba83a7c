// The ranks of a data-parallel training run and the two collectives it needs (docs/parallel.md):
// an allgather in rank order (BatchNorm statistics, step reports, the stop decision) and a sum
// (gradients). One process is a SingleRank; mpirun-launched processes share an MpiCommunicator
// (host/parallel/mpi_ranks.h).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"

namespace oanet::parallel {

// How Communicator::sum adds the ranks' values.
enum class Reduction {
  kOrdered,  // every rank receives every rank's values and adds them in rank order, in double:
             // the same bits on every rank and in every run with the same rank count
  kMpi,      // MPI_Allreduce's own algorithm, in float: less traffic for many ranks, in an
             // order MPI chooses
};

std::string reduction_name(Reduction reduction);
Reduction parse_reduction(const std::string& name);  // "ordered" | "mpi", else oanet::Error

struct RankOptions {
  Reduction reduction = Reduction::kOrdered;
  // A collective that has not completed after this long names the ranks it still waits for and
  // ends the job (RankFailure). It must outlast what rank 0 does alone between two steps:
  // validation and checkpoints.
  double timeout_seconds = 600;
};

// Time and bytes in collectives, waiting for other ranks included (bench, docs/PERFORMANCE.md).
struct CollectiveStats {
  std::int64_t calls = 0;
  std::int64_t bytes_sent = 0;
  double seconds = 0;
};

// Another rank died, hung or failed a collective: exit code 5 after every rank is stopped.
class RankFailure : public Error {
 public:
  using Error::Error;
};

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }

  // Every rank's |mine| in rank order: size() × mine.size() values on every rank. All ranks call
  // it in the same order with the same count; |what| names the collective in a RankFailure.
  virtual std::vector<double> allgather(std::span<const double> mine, std::string_view what) = 0;
  // |values| ← |scale| × their elementwise sum over the ranks (RankOptions::reduction; the
  // ordered sum is scaled in double, so a mean of equal values returns them unchanged).
  virtual void sum(std::span<float> values, double scale, std::string_view what) = 0;
  virtual CollectiveStats stats() const = 0;
};

// One process: every collective returns its own input.
class SingleRank final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<double> allgather(std::span<const double> mine, std::string_view) override {
    return {mine.begin(), mine.end()};
  }
  void sum(std::span<float> values, double scale, std::string_view) override {
    if (scale != 1.0)
      for (float& v : values) v = static_cast<float>(scale * v);
  }
  CollectiveStats stats() const override { return {}; }
};

// The mean over the ranks: sum() scaled by 1/size().
void mean_over_ranks(Communicator& ranks, std::span<float> values, std::string_view what);
// The largest of every rank's |mine|, on every rank.
double max_over_ranks(Communicator& ranks, double mine, std::string_view what);

}  // namespace oanet::parallel
