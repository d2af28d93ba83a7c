// The BatchNorm statistics of the global batch from those of the ranks' equal shards, as
// synchronized BatchNorm needs them (docs/parallel.md): per channel
//   μ = mean_r μ_r,   σ² = mean_r (σ²_r + (μ_r − μ)²)   (biased, as BatchNorm normalizes with),
// the exact decomposition of the variance over equal groups, without E[x²] − μ² cancellation.
#pragma once
#include <span>
#include <string_view>

#include "host/parallel/communicator.h"

namespace oanet::parallel {

// |mean| and |var|: this rank's per-channel statistics (same length), replaced by the global
// batch's; every rank computes the same values in rank order.
void make_moments_global(Communicator& ranks, std::span<double> mean, std::span<double> var,
                         std::string_view what);

}  // namespace oanet::parallel
