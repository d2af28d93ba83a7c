// The training order: each epoch a fresh seeded shuffle of all pairs, consumed in batches (the
// last batch of an epoch is shorter, as with the published DataLoader, which does not drop it).
// The whole data pipeline is a pure function of (seed, epoch, position), so a run stopped and
// resumed from SamplerState sees exactly the same batches, crops included.
#pragma once
#include <cstdint>
#include <vector>

namespace oanet {

struct SamplerState {
  std::uint64_t seed = 0;
  std::int64_t epoch = 0;     // 0-based
  std::int64_t position = 0;  // pairs of this epoch's order already handed out
};

struct SampledBatch {
  std::vector<std::int64_t> indices;  // pair indices, in batch order
  std::uint64_t crop_seed = 0;        // for make_batch: derived from (seed, epoch, position)
  std::int64_t epoch = 0;
};

class EpochSampler {
 public:
  EpochSampler(std::int64_t dataset_size, std::uint64_t seed);

  // The next batch of at most |batch_size| pairs; starts the next epoch when this one is used up.
  SampledBatch next(std::int64_t batch_size);

  SamplerState state() const { return state_; }
  // Continues exactly where |state| was taken (same seed required by construction of the order).
  void restore(const SamplerState& state);
  // The shuffled order of |epoch| (a permutation of 0..size−1).
  std::vector<std::int64_t> epoch_order(std::int64_t epoch) const;

 private:
  std::int64_t size_;
  SamplerState state_;
  std::vector<std::int64_t> order_;  // epoch_order(state_.epoch)
};

}  // namespace oanet
