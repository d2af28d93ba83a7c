#include "host/data/epoch_sampler.h"

#include <algorithm>
#include <numeric>

#include "base/error.h"
#include "host/data/seeded_random.h"

namespace oanet {
namespace {}  // namespace

EpochSampler::EpochSampler(std::int64_t dataset_size, std::uint64_t seed) : size_(dataset_size) {
  OANET_CHECK(dataset_size > 0, "the training set is empty: nothing to sample");
  state_.seed = seed;
  order_ = epoch_order(0);
}

std::vector<std::int64_t> EpochSampler::epoch_order(std::int64_t epoch) const {
  std::vector<std::int64_t> order(static_cast<std::size_t>(size_));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(mix_seed(state_.seed ^ mix_seed(static_cast<std::uint64_t>(epoch))));
  // Fisher–Yates written out: std::shuffle's algorithm is implementation-defined and the order
  // must be the same with every standard library.
  for (std::int64_t i = size_ - 1; i > 0; --i)
    std::swap(order[i], order[uniform_index(rng, i + 1)]);
  return order;
}

SampledBatch EpochSampler::next(std::int64_t batch_size) {
  OANET_CHECK(batch_size > 0, "batch size must be positive, got ", batch_size);
  if (state_.position >= size_) {
    ++state_.epoch;
    state_.position = 0;
    order_ = epoch_order(state_.epoch);
  }
  SampledBatch out;
  out.epoch = state_.epoch;
  out.crop_seed =
      mix_seed(mix_seed(state_.seed ^ 0x5eed) ^ mix_seed(static_cast<std::uint64_t>(state_.epoch)) ^
               static_cast<std::uint64_t>(state_.position));
  const std::int64_t end = std::min(size_, state_.position + batch_size);
  out.indices.assign(order_.begin() + state_.position, order_.begin() + end);
  state_.position = end;
  return out;
}

void EpochSampler::restore(const SamplerState& state) {
  OANET_CHECK(state.epoch >= 0 && state.position >= 0 && state.position <= size_,
              "cannot resume the data order at epoch ", state.epoch, ", position ", state.position,
              ": the training set has ", size_,
              " pairs (was the checkpoint made with another data file?)");
  state_ = state;
  order_ = epoch_order(state_.epoch);
}

}  // namespace oanet
