// One rank's replica in data-parallel training (docs/parallel.md), behind the ModelBackend
// interface, so that the trainer drives R ranks as it drives one backend. Every rank is given the
// same global batch (the sampler is a pure function of its state, so every rank draws it alike);
// rank r trains on the r-th of R equal, contiguous shards. The replica's BatchNorm statistics and
// gradients are made those of the global batch inside its step (layers::NetworkOptions::ranks,
// over the same ranks), so every rank applies the same update; this class makes the step's
// report global and shards the training-mode forward.
#pragma once
#include <memory>

#include "host/core/model_api.h"
#include "host/parallel/communicator.h"

namespace oanet::parallel {

// Samples [rank·B/R, (rank + 1)·B/R) of |batch| (B a multiple of R, else oanet::Error).
Batch shard_of(const Batch& batch, int rank, int ranks);

class DataParallelBackend final : public ModelBackend {
 public:
  // |replica| must synchronize its BatchNorm over |ranks| (the CPU reference does not).
  DataParallelBackend(std::unique_ptr<ModelBackend> replica, Communicator& ranks);

  std::string name() const override { return replica_->name(); }
  const ModelConfig& config() const override { return replica_->config(); }
  void set_state(const ModelState<float>& state) override { replica_->set_state(state); }
  ModelState<float> state() const override { return replica_->state(); }
  void set_adam_state(const AdamState& adam) override { replica_->set_adam_state(adam); }
  AdamState adam_state() const override { return replica_->adam_state(); }

  // Eval mode: the whole batch on this rank alone (rank 0 validates; no collective). Training
  // mode: this rank's shard, every rank's stages gathered in batch order (a collective).
  ForwardResult forward(const Batch& batch, bool training) override;
  // A collective: this rank's shard, and the report of the global batch (losses, precision and
  // recall averaged over the ranks' equal shards, degenerate samples summed).
  StepReport train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                        const AdamConfig& adam) override;
  std::vector<float> gradients() const override { return replica_->gradients(); }

 private:
  std::unique_ptr<ModelBackend> replica_;
  Communicator& ranks_;
};

}  // namespace oanet::parallel
