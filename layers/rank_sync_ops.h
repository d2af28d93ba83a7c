// Recording of the data-parallel collectives inside a training graph (docs/parallel.md): device
// ranges copied into the Recorder's HostShared staging buffer, one host step that exchanges them
// with the other ranks (host/parallel), and the results copied back, so that the kernels after
// it see the global batch's values. Recorded only where Recorder::synced().
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "layers/recorder.h"

namespace oanet::layers {

// Floats of staging a graph of |config| needs (the largest of the exchanges below).
std::uint64_t rank_staging_floats(std::uint64_t parameter_floats, std::uint32_t max_channels);

// Each range ← its mean over the ranks (one exchange for all of them): BatchNorm's dγ, dβ, whose
// sums over the batch the backward of the input needs, and the whole gradient.
void record_mean_over_ranks(const Recorder& rec, const std::vector<rt::BufferRange>& ranges,
                            const std::string& what);

// |mean| and |var|: a BatchNorm's statistics of this rank's shard as float pairs (2×G each, the
// hi parts then the lo parts), replaced by those of the global batch (parallel::make_moments_global).
void record_global_moments(const Recorder& rec, rt::BufferRange mean, rt::BufferRange var,
                           std::uint32_t channels, const std::string& what);

}  // namespace oanet::layers
