// CpuBackend, the CPU reference behind ModelBackend: a training step updates the parameters with
// Adam, a non-finite gradient skips the update, degenerate eight-point samples are counted.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/reference/cpu_backend.h"
#include "tests/reference/gradient_check.h"
#include "tests/support/random_batch.h"

namespace oanet::reference {
namespace {

ModelState<float> random_state(const ModelConfig& config, std::uint32_t seed) {
  const ModelTables tables = build_model_tables(config);
  ModelState<float> state;
  state.parameters = test::random_vector<float>(tables.parameters.total_size(), seed, -0.5, 0.5);
  state.buffers = test::random_vector<float>(tables.buffers.total_size(), seed + 1, 0.5, 1.5);
  return state;
}

TEST(CpuBackend, TrainStepAppliesAdamAndReportsEveryStage) {
  const ModelConfig config = test::tiny_config();
  CpuBackend backend(config);
  const ModelState<float> before = random_state(config, 50);
  backend.set_state(before);
  const StepReport report =
      backend.train_step(test::random_batch(2, 30, 0, 51), 20000, LossConfig{}, AdamConfig{});
  ASSERT_FALSE(report.skipped);
  ASSERT_EQ(report.stages.size(), 2u);
  EXPECT_TRUE(std::isfinite(report.loss_total));
  EXPECT_DOUBLE_EQ(report.loss_total, report.stages[0].loss + report.stages[1].loss);
  EXPECT_EQ(backend.adam_state().step, 1);
  EXPECT_NE(backend.state().parameters, before.parameters);
  EXPECT_EQ(backend.state().num_batches_tracked, before.num_batches_tracked + 1);
  // Adam's first step moves every parameter with a non-zero gradient by about lr.
  const auto after = backend.state().parameters;
  const auto grads = backend.gradients();
  for (std::size_t i = 0; i < after.size(); ++i) {
    if (std::abs(grads[i]) > 1e-6f) {
      EXPECT_NEAR(std::abs(after[i] - before.parameters[i]), 1e-3, 1e-4) << i;
    }
  }
}

TEST(CpuBackend, NonFiniteGradientSkipsTheUpdate) {
  const ModelConfig config = test::tiny_config();
  CpuBackend backend(config);
  const ModelState<float> before = random_state(config, 52);
  backend.set_state(before);
  Batch batch = test::random_batch(2, 30, 0, 53);
  batch.xs[5] = std::numeric_limits<float>::quiet_NaN();
  const StepReport report = backend.train_step(batch, 20000, LossConfig{}, AdamConfig{});
  EXPECT_TRUE(report.skipped);
  EXPECT_EQ(backend.state().parameters, before.parameters);
  EXPECT_EQ(backend.adam_state().step, 0);
}

TEST(CpuBackend, AllWeightsZeroIsCountedDegenerateAndStaysFinite) {
  const ModelConfig config = test::tiny_config();
  CpuBackend backend(config);
  ModelState<float> state = random_state(config, 54);
  const ModelTables tables = build_model_tables(config);
  for (int stage = 0; stage < config.stages(); ++stage)  // every logit negative: w = 0
    state.parameters[tables.parameters.at(config.stage_prefix(stage) + ".output.bias").offset] =
        -100.0f;
  backend.set_state(state);
  const Batch batch = test::random_batch(2, 30, 0, 55);
  const ForwardResult result = backend.forward(batch, false);
  EXPECT_EQ(result.degenerate_samples, 2 * config.stages());
  for (const StageOutput& s : result.stages)
    for (double e : s.e_hat) EXPECT_TRUE(std::isfinite(e));
  const StepReport report = backend.train_step(batch, 20000, LossConfig{}, AdamConfig{});
  EXPECT_EQ(report.degenerate_samples, 2 * config.stages());
  EXPECT_FALSE(report.skipped);  // finite: the degenerate samples contribute a zero gradient
}

}  // namespace
}  // namespace oanet::reference
