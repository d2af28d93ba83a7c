// Training on several dump files at once (`oanet train --data real.h5:3 --data synth.h5:1`): each
// file keeps its own seeded epoch order (epoch_sampler.h), and every batch slot draws its file in
// proportion to the weights. One file is exactly today's single-file sampler, so the data order
// of a one-file run does not depend on this layer. Every draw is a pure function of
// (seed, draws so far), so a run resumed from MixtureState sees the same batches, crops included.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/data/epoch_sampler.h"

namespace oanet {

// More --data files than this is surely a mistake (and bounds what a checkpoint may declare).
inline constexpr std::size_t kMaxTrainFiles = 64;

struct DataSource {
  std::string path;
  double weight = 1;  // share of the drawn samples: weight / Σ weights
};

// "PATH" or "PATH:WEIGHT" (the last ':' followed by a finite number > 0 is the weight, so a path
// with colons still works). Throws oanet::Error naming |spec| when the weight is not a positive
// finite number.
DataSource parse_data_source(const std::string& spec);

// Where each file's order stands (its seed follows from the run's seed and the file's place).
struct SourcePosition {
  std::int64_t epoch = 0;
  std::int64_t position = 0;
};

struct MixtureState {
  std::vector<SourcePosition> sources;  // one per file
  std::int64_t draws = 0;               // samples drawn so far (several files only)
};

// A pair of one file of the mixture.
struct MixtureIndex {
  int source = 0;
  std::int64_t index = 0;
};

struct MixtureBatch {
  std::vector<MixtureIndex> pairs;  // in batch order
  std::uint64_t crop_seed = 0;
};

class MixtureSampler {
 public:
  // |sizes|[i] pairs in file i, drawn with |weights|[i] (both the same length, ≥ 1).
  MixtureSampler(const std::vector<std::int64_t>& sizes, const std::vector<double>& weights,
                 std::uint64_t seed);

  // One file: that file's next batch (the last of an epoch shorter, as published). Several: a
  // full batch, each slot's file drawn by weight and its pair the next of that file's order.
  MixtureBatch next(std::int64_t batch_size);

  MixtureState state() const;
  // Throws oanet::Error when |state| does not fit these files (count or position).
  void restore(const MixtureState& state);

 private:
  int draw_source();

  std::uint64_t seed_;
  std::vector<double> cumulative_;  // normalized cumulative weights, last = 1
  std::vector<EpochSampler> samplers_;
  std::int64_t draws_ = 0;
};

}  // namespace oanet
