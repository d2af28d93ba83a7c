// Batching as the published collate_fn does it (§5.6): every sample is cropped to the smallest N
// in the batch by sampling without replacement — never zero-padded, because InstanceNorm and the
// softmaxes see every position.
#pragma once
#include <cstdint>
#include <vector>

#include "host/core/model_api.h"
#include "host/data/dataset.h"

namespace oanet {

// Fills an oanet::Batch from |samples| (all with the same side-channel count). A sample with more
// than the minimum N keeps a random subset (without replacement, in the sampled order, as
// np.random.choice returns it) drawn from an RNG seeded with |crop_seed|, so a batch is a pure
// function of (samples, crop_seed). Throws oanet::Error on an empty batch or mixed side channels.
Batch make_batch(const std::vector<Sample>& samples, std::uint64_t crop_seed);

}  // namespace oanet
