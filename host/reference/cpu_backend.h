// The CPU networks as a ModelBackend: the float32 OanetModel driven by the trainer, the
// evaluator and check-parity through the same interface as the Vulkan network. CpuBackend is the
// CPU reference; host/cpu/fast_cpu_backend.h the fast CPU network on the same code.
//
// train_step: training-mode forward, the losses of every stage, backward, then one Adam update —
// skipped (StepReport::skipped) when any gradient is NaN or Inf, as the published NaN guard does.
// Samples whose eight-point problem is degenerate (host/geometry/eight_point.h) get a defined
// e_hat and a zero eight-point gradient, and are counted in degenerate_samples.
// A shape whose activations would not fit the host's available memory is refused with
// ShapeTooLarge before anything is allocated (host/reference/reference_footprint.h; the fast
// network keeps less than the reference, so the reference's footprint bounds it).
#pragma once
#include <algorithm>
#include <cmath>

#include "host/core/model_api.h"
#include "host/reference/adam.h"
#include "host/reference/oanet_model.h"
#include "host/reference/reference_footprint.h"

namespace oanet::reference {

template <class Network>
class CpuModelBackend final : public ModelBackend {
 public:
  explicit CpuModelBackend(const ModelConfig& config) : model_(config) {}

  std::string name() const override { return Network::kName; }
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
  const OanetModel<float, Network>& model() const { return model_; }

 private:
  // Throws ShapeTooLarge unless |batch| fits beside what the largest shape so far holds.
  void reserve(const Batch& batch, bool training);

  OanetModel<float, Network> model_;
  AdamState adam_;
  std::uint64_t held_bytes_ = 0;  // the peak bytes of the largest shape run so far
};

using CpuBackend = CpuModelBackend<ReferenceNetwork>;

template <class Network>
void CpuModelBackend<Network>::reserve(const Batch& batch, bool training) {
  const std::uint64_t need = reference_peak_bytes(config(), batch.batch, batch.points, training);
  if (need <= held_bytes_) return;  // nothing new to allocate: the host need not be asked
  check_reference_fits(config(), batch.batch, batch.points, training, held_bytes_,
                       available_host_memory());
  held_bytes_ = need;
}

template <class Network>
ForwardResult CpuModelBackend<Network>::forward(const Batch& batch, bool training) {
  reserve(batch, false);
  model_.forward(ModelInputs<float>::from_batch(batch), training);
  ForwardResult result;
  for (const auto& stage : model_.stages())
    result.stages.push_back(StageOutput{{stage.block.logits.begin(), stage.block.logits.end()},
                                        {stage.e_hat.begin(), stage.e_hat.end()}});
  result.degenerate_samples = model_.degenerate_samples();
  return result;
}

template <class Network>
StepReport CpuModelBackend<Network>::train_step(const Batch& batch, std::int64_t step,
                                                const LossConfig& loss, const AdamConfig& adam) {
  reserve(batch, true);
  const auto inputs = ModelInputs<float>::from_batch(batch);
  model_.forward(inputs, true);
  StepReport report;
  report.stages = model_.losses(inputs, step, loss);
  for (const StageLosses& l : report.stages) report.loss_total += l.loss;
  report.degenerate_samples = model_.degenerate_samples();
  model_.backward(inputs);
  const std::vector<float>& g = model_.gradients();
  report.skipped = !std::all_of(g.begin(), g.end(), [](float x) { return std::isfinite(x); });
  if (!report.skipped) adam_update(adam, g, model_.parameters(), adam_);
  return report;
}

extern template class CpuModelBackend<ReferenceNetwork>;

}  // namespace oanet::reference
