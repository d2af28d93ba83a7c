#include "host/parallel/communicator.h"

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

bool any_rank(Communicator& ranks, bool mine, std::string_view what) {
  const double flag = mine ? 1.0 : 0.0;
  for (double v : ranks.allgather(std::span<const double>(&flag, 1), what))
    if (v != 0) return true;
  return false;
}

}  // namespace oanet::parallel
