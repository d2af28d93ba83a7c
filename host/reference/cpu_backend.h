// The CPU reference as a ModelBackend: the float32 OanetModel driven by the trainer, the
// evaluator and check-parity through the same interface as the Vulkan network.
//
// train_step: training-mode forward, the losses of every stage, backward, then one Adam update —
// skipped (StepReport::skipped) when any gradient is NaN or Inf, as the published NaN guard does.
// Samples whose eight-point problem is degenerate (host/geometry/eight_point.h) get a defined
// e_hat and a zero eight-point gradient, and are counted in degenerate_samples.
// A shape whose activations would not fit the host's available memory is refused with
// ShapeTooLarge before anything is allocated (host/reference/reference_footprint.h).
#pragma once
#include "host/core/model_api.h"
#include "host/reference/oanet_model.h"

namespace oanet::reference {

class CpuBackend final : public ModelBackend {
 public:
  explicit CpuBackend(const ModelConfig& config);

  std::string name() const override { return "cpu"; }
  const ModelConfig& config() const override { return model_.config(); }

  void set_state(const ModelState<float>& state) override { model_.set_state(state); }
  ModelState<float> state() const override { return model_.state(); }
  void set_adam_state(const AdamState& adam) override { adam_ = adam; }
  AdamState adam_state() const override { return adam_; }

  ForwardResult forward(const Batch& batch, bool training) override;
  StepReport train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                        const AdamConfig& adam) override;
  std::vector<float> gradients() const override { return model_.gradients(); }

  // The model itself, for what the interface does not expose (saved activations).
  const OanetModel<float>& model() const { return model_; }

 private:
  // Throws ShapeTooLarge unless |batch| fits beside what the largest shape so far holds.
  void reserve(const Batch& batch, bool training);

  OanetModel<float> model_;
  AdamState adam_;
  std::uint64_t held_bytes_ = 0;  // the peak bytes of the largest shape run so far
};

}  // namespace oanet::reference
