// What a training run stores beyond the model (host/core/checkpoint.h): the sampler position,
// the NaN-guard count, the best validation score and the options a resumed run must share, kept
// in the checkpoint's metadata so that --resume continues exactly.
#pragma once
#include <cstdint>
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/data_mixture.h"
#include "host/train/train_options.h"

namespace oanet {

struct TrainingState {
  std::uint64_t seed = 0;     // the run's --seed
  MixtureState sampler;       // where the data order stands, per training file
  std::int64_t skipped = 0;   // NaN-guard skips so far
  double best_score = -1;     // best validation mAP@20 proxy (-1: none yet)
  std::int64_t best_step = -1;
  std::int64_t batch_size = 0;
  DataOptions data;
  std::vector<double> train_weights;      // per training file (paths are not compared)
  std::vector<std::int64_t> train_sizes;  // pairs per training file (empty: not recorded)
};

// Adds |state| to |checkpoint|'s metadata (published key "best_acc" for the best score).
void put_training_state(const TrainingState& state, Checkpoint& checkpoint);
// Reads it back; throws oanet::Error naming |path| and the key when a key is missing (a
// checkpoint that was not written by `oanet train` cannot be resumed).
TrainingState get_training_state(const Checkpoint& checkpoint, const std::string& path);

// Throws oanet::Error naming the option (prefixed by |use|, e.g. "--checkpoint") when the model
// of a checkpoint (|checkpoint|, from |path|) is not the one |model| describes: topology, side
// channels or mode.
void check_same_model(const ModelConfig& model, const ModelConfig& checkpoint,
                      const std::string& path, const char* use);

// Throws oanet::Error naming the option when |options| cannot continue the run of |checkpoint|
// (different model, seed, batch size, data options, or training files of other sizes or weights:
// the data order would not be the same). |train_sizes| are the pairs of options.train_sets.

void check_resume_compatible(const TrainOptions& options,
                             const std::vector<std::int64_t>& train_sizes,
                             const Checkpoint& checkpoint, const TrainingState& state,
                             const std::string& path);

}  // namespace oanet
