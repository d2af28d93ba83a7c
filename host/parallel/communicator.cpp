#include "host/parallel/communicator.h"

#include <algorithm>

namespace oanet::parallel {

std::string reduction_name(Reduction reduction) {
  return reduction == Reduction::kOrdered ? "ordered" : "mpi";
}

Reduction parse_reduction(const std::string& name) {
  if (name == "ordered") return Reduction::kOrdered;
  OANET_CHECK(name == "mpi", "unknown reduction '", name, "' (ordered or mpi)");
  return Reduction::kMpi;
}

void mean_over_ranks(Communicator& ranks, std::span<float> values, std::string_view what) {
  if (ranks.size() == 1) return;
  ranks.sum(values, 1.0 / ranks.size(), what);
}

double max_over_ranks(Communicator& ranks, double mine, std::string_view what) {
  double most = mine;
  for (double v : ranks.allgather(std::span<const double>(&mine, 1), what))
    most = std::max(most, v);
  return most;
}

}  // namespace oanet::parallel
