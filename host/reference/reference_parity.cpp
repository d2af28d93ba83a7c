#include "host/reference/reference_parity.h"

#include "host/reference/oanet_model.h"

namespace oanet::reference {
namespace {

template <class T>
ForwardResult forward_result(const OanetModel<T>& model) {
  ForwardResult result;
  for (const StageSaved<T>& stage : model.stages())
    result.stages.push_back(StageOutput{{stage.block.logits.begin(), stage.block.logits.end()},
                                        {stage.e_hat.begin(), stage.e_hat.end()}});
  result.degenerate_samples = model.degenerate_samples();
  return result;
}

template <class T>
std::vector<double> to_double(const std::vector<T>& v) {
  return {v.begin(), v.end()};
}

}  // namespace

template <class T>
ParityRun run_reference_parity(const ParityFixture& fixture) {
  OanetModel<T> model(fixture.config);
  model.set_state(fixture.state);
  const auto inputs = ModelInputs<T>::from_batch(fixture.batch);
  ParityRun run;
  model.forward(inputs, false);
  run.eval = forward_result(model);

  model.forward(inputs, true);
  run.train = forward_result(model);
  const OanBlockSaved<T>& stage0 = model.stages()[0].block;
  run.activations = std::map<std::string, std::vector<double>>{
      {"conv1", to_double(stage0.conv1)},     {"l1_1", to_double(stage0.l1_1.back())},
      {"down1", to_double(stage0.down1)},     {"l2", to_double(stage0.l2.back())},
      {"up1", to_double(stage0.up1)},         {"l1_2", to_double(stage0.l1_2.back())},
      {"output", to_double(stage0.logits)}};
  run.step.stages = model.losses(inputs, fixture.step, fixture.loss);
  for (const StageLosses& l : run.step.stages) run.step.loss_total += l.loss;
  run.step.degenerate_samples = model.degenerate_samples();
  model.backward(inputs);
  run.gradients = to_double(model.gradients());
  run.running_after = to_double(model.buffers());
  return run;
}

template ParityRun run_reference_parity<float>(const ParityFixture&);
template ParityRun run_reference_parity<double>(const ParityFixture&);

}  // namespace oanet::reference
