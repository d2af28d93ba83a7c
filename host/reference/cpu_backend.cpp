#include "host/reference/cpu_backend.h"

#include <algorithm>
#include <cmath>

#include "host/reference/adam.h"
#include "host/reference/reference_footprint.h"

namespace oanet::reference {

CpuBackend::CpuBackend(const ModelConfig& config) : model_(config) {}

void CpuBackend::reserve(const Batch& batch, bool training) {
  const std::uint64_t need = reference_peak_bytes(config(), batch.batch, batch.points, training);
  if (need <= held_bytes_) return;  // nothing new to allocate: the host need not be asked
  check_reference_fits(config(), batch.batch, batch.points, training, held_bytes_,
                       available_host_memory());
  held_bytes_ = need;
}

ForwardResult CpuBackend::forward(const Batch& batch, bool training) {
  reserve(batch, false);
  model_.forward(ModelInputs<float>::from_batch(batch), training);
  ForwardResult result;
  for (const StageSaved<float>& stage : model_.stages())
    result.stages.push_back(StageOutput{{stage.block.logits.begin(), stage.block.logits.end()},
                                        {stage.e_hat.begin(), stage.e_hat.end()}});
  result.degenerate_samples = model_.degenerate_samples();
  return result;
}

StepReport CpuBackend::train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                                  const AdamConfig& adam) {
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

}  // namespace oanet::reference
