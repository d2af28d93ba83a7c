// The whole OANet on the GPU (layers::VulkanBackend) against the CPU reference backend
// (reference::CpuBackend) through the ModelBackend interface, from the same weights and batch:
// eval and training-mode forward (logits and E of every stage, running statistics), one training
// step (losses, every parameter gradient, the updated parameters and Adam moments), replay of the
// recorded graphs with new data, bit-identical determinism, and the NaN guard.
//
// Configuration: 2 stages of depth 4 (two blocks per part, so the ping-pong of gradients is
// exercised), C = 16, K = 9 (not a power of two), N = 83, B = 2 (and B = 1, N = 61).
// Tolerances (relative, max|gpu − cpu| / max|cpu|, both in float32). The forward rounds where the
// CPU reference's float path rounds (compensated sums and float-pair statistics, every output
// rounded once: docs/numerics.md, "Accuracy"), so stage 0's logits agree to 1e-5; later
// stages 1e-4 (measured 5e-5): their input holds stage 0's unnormalized residual,
// which amplifies the last-place differences that remain. E 1e-3 (through the eigenvector, whose
// float32 sensitivity is 1/gap; the CPU accumulates XwX in double, the GPU in a float32 tree);
// losses 1e-4; gradients per tensor 2e-4 in stage 0 and 1e-3 later (measured 4e-4), with the
// fixtures' floor (1e-3 of the largest gradient) for tensors whose exact gradient is ~0; the Adam
// update to 1% of lr where the gradient is determined. Every case runs in both precision modes
// (layers/precision.h); the fast mode's tolerances are stated at kFastTolerances.
#include <gtest/gtest.h>

#include <cmath>

#include "host/reference/cpu_backend.h"
#include "layers/vulkan_backend.h"
#include "tests/layers/gpu_test_support.h"
#include "tests/layers/random_model.h"
#include "tests/support/random_batch.h"

namespace oanet::test {
namespace {

// Stage 0, then the later stages (see the file comment), per precision mode.
struct ModelTolerances {
  double logits[2], gradients[2];
  double adam_m, adam_v;  // the whole moment vectors after the first step
};
constexpr ModelTolerances kExactTolerances{{1e-5, 1e-4}, {2e-4, 1e-3}, 5e-3, 1e-2};
// Fast mode (plain float32 convolutions, float statistics, pooling products summed in chunks):
// measured up to 3.1e-6 and 1.6e-4 for the logits, about 2–3× below these bounds; gradients 2.1e-3
// in later stages at B 1, and 3.4e-2 at B 2. That one is this random model's sensitivity, not a
// kernel's error: the chunked pooling sums are within 2.2·2⁻²⁴ of their terms' size
// (CompensatedMatmul.ChunkedPairProduct*), and replacing them by exact mode's compensated ones,
// all else equal, moves the later-stage gradients by 0.9% of the largest gradient, where that GPU
// run is within 0.03% of the CPU. The published weights keep every later-stage gradient group
// inside the fixtures' 3× rule in fast mode (docs/numerics.md). The Adam moments follow: m within
// 0.92% (2e-2), v = g² within twice that (4e-2).
constexpr ModelTolerances kFastTolerances{{1e-5, 5e-4}, {1e-3, 7e-2}, 2e-2, 4e-2};
const ModelTolerances& tolerances(layers::Precision precision) {
  return precision == layers::Precision::kExact ? kExactTolerances : kFastTolerances;
}

ModelConfig model_config() { return small_model_config(); }

// max over samples of min(|a − b|, |a + b|) / max|b|: E is defined up to sign.
double e_error(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0, scale = 0;
  for (double v : b) scale = std::max(scale, std::abs(v));
  for (std::size_t s = 0; s * 9 < b.size(); ++s) {
    double plus = 0, minus = 0;
    for (int k = 0; k < 9; ++k) {
      plus = std::max(plus, std::abs(a[9 * s + k] - b[9 * s + k]));
      minus = std::max(minus, std::abs(a[9 * s + k] + b[9 * s + k]));
    }
    worst = std::max(worst, std::min(plus, minus));
  }
  return worst / scale;
}

void expect_forward_match(const ForwardResult& gpu, const ForwardResult& cpu,
                          const ModelTolerances& tolerance = kExactTolerances) {
  ASSERT_EQ(gpu.stages.size(), cpu.stages.size());
  for (std::size_t s = 0; s < cpu.stages.size(); ++s) {
    EXPECT_LE(relative_error(gpu.stages[s].logits, cpu.stages[s].logits),
              tolerance.logits[s == 0 ? 0 : 1])
        << "stage " << s;
    EXPECT_LE(e_error(gpu.stages[s].e_hat, cpu.stages[s].e_hat), 1e-3) << "stage " << s;
  }
  EXPECT_EQ(gpu.degenerate_samples, cpu.degenerate_samples);
}

struct ModelShape {
  std::int64_t batch, points;
  layers::Precision precision;
};

class ModelTest : public VulkanTest, public ::testing::WithParamInterface<ModelShape> {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    model_ = random_model(model_config(), 7);
    layers::NetworkOptions options;
    options.precision = GetParam().precision;
    gpu_ = std::make_unique<layers::VulkanBackend>(model_config(), ctx(), options);
    cpu_ = std::make_unique<reference::CpuBackend>(model_config());
    gpu_->set_state(model_.state());
    cpu_->set_state(model_.state());
  }
  void TearDown() override {
    gpu_.reset();
    VulkanTest::TearDown();
  }
  RandomModel model_;
  std::unique_ptr<layers::VulkanBackend> gpu_;
  std::unique_ptr<reference::CpuBackend> cpu_;
};

TEST_P(ModelTest, EvalAndTrainForwardMatchCpu) {
  const Batch batch = random_batch(GetParam().batch, GetParam().points, 0, 101);
  const ModelTolerances& tolerance = tolerances(GetParam().precision);
  expect_forward_match(gpu_->forward(batch, false), cpu_->forward(batch, false), tolerance);
  expect_forward_match(gpu_->forward(batch, true), cpu_->forward(batch, true), tolerance);
  const ModelState<float> g = gpu_->state(), c = cpu_->state();
  EXPECT_LE(relative_error(g.buffers, c.buffers), 1e-4) << "running statistics";
  EXPECT_EQ(g.num_batches_tracked, c.num_batches_tracked);
  // Replay of the recorded graphs with different data.
  const Batch other = random_batch(GetParam().batch, GetParam().points, 0, 202);
  expect_forward_match(gpu_->forward(other, false), cpu_->forward(other, false), tolerance);
}

TEST_P(ModelTest, TrainStepMatchesCpu) {
  const Batch batch = random_batch(GetParam().batch, GetParam().points, 0, 303);
  LossConfig loss;
  loss.loss_essential_init_iter = 0;  // both terms active, as in the fixtures
  const AdamConfig adam;
  const StepReport g = gpu_->train_step(batch, 0, loss, adam);
  const StepReport c = cpu_->train_step(batch, 0, loss, adam);
  ASSERT_FALSE(g.skipped);
  ASSERT_EQ(g.stages.size(), c.stages.size());
  for (std::size_t s = 0; s < c.stages.size(); ++s) {
    SCOPED_TRACE("stage " + std::to_string(s));
    EXPECT_NEAR(g.stages[s].classif, c.stages[s].classif, 1e-4 * std::abs(c.stages[s].classif));
    EXPECT_NEAR(g.stages[s].geo, c.stages[s].geo, 1e-3 * std::abs(c.stages[s].geo) + 1e-9);
    EXPECT_NEAR(g.stages[s].l2, c.stages[s].l2, 1e-3 * std::abs(c.stages[s].l2) + 1e-9);
    EXPECT_DOUBLE_EQ(g.stages[s].precision, c.stages[s].precision);
    EXPECT_DOUBLE_EQ(g.stages[s].recall, c.stages[s].recall);
  }
  const std::vector<float> gg = gpu_->gradients(), cg = cpu_->gradients();
  double largest = 0;
  for (float v : cg) largest = std::max(largest, double(std::abs(v)));
  const ModelTables tables = build_model_tables(model_config());
  for (const TensorSpec& spec : tables.parameters.specs()) {
    const std::vector<double> a(gg.begin() + spec.offset, gg.begin() + spec.offset + spec.size);
    const std::vector<double> b(cg.begin() + spec.offset, cg.begin() + spec.offset + spec.size);
    EXPECT_LE(relative_error(a, b, 1e-3 * largest),
              tolerances(GetParam().precision).gradients[spec.stage == 0 ? 0 : 1])
        << spec.name;
  }
  // Adam's first step moves a parameter by lr · m̂/√v̂ = ±lr whatever |g|, so where the gradient
  // is ~0 its sign (float noise) decides; compare the update where the gradient is determined.
  const std::vector<float> gp = gpu_->state().parameters, cp = cpu_->state().parameters;
  const std::vector<float> p0 = model_.state().parameters;
  double worst = 0;
  for (std::size_t i = 0; i < cp.size(); ++i) {
    if (std::abs(cg[i]) < 1e-2 * largest) continue;
    worst = std::max(worst, std::abs(double(gp[i] - p0[i]) - double(cp[i] - p0[i])));
  }
  EXPECT_LE(worst, 1e-2 * adam.lr) << "Adam update differs by more than 1% of lr";
  const AdamState ga = gpu_->adam_state(), ca = cpu_->adam_state();
  EXPECT_EQ(ga.step, ca.step);
  const ModelTolerances& tolerance = tolerances(GetParam().precision);
  EXPECT_LE(relative_error(ga.m, ca.m, 1e-3 * largest * 0.1), tolerance.adam_m);  // m = 0.1 g
  EXPECT_LE(relative_error(ga.v, ca.v, 1e-6 * largest * largest * 0.001),  // v = 0.001 g²
            tolerance.adam_v);
  EXPECT_LE(relative_error(gpu_->state().buffers, cpu_->state().buffers), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Shapes, ModelTest,
                         ::testing::Values(ModelShape{2, 83, layers::Precision::kExact},
                                           ModelShape{1, 61, layers::Precision::kExact},
                                           ModelShape{2, 83, layers::Precision::kFast},
                                           ModelShape{1, 61, layers::Precision::kFast}));

// The same input gives bit-identical outputs, gradients and updates, run after run (no float
// atomics; fixed reduction trees), also across two freshly built networks.
TEST_F(VulkanTest, ModelIsDeterministic) {
  const RandomModel m = random_model(model_config(), 9);
  const Batch batch = random_batch(2, 77, 0, 404);
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  std::vector<std::vector<float>> gradients, parameters;
  std::vector<std::vector<double>> logits;
  for (int run = 0; run < 3; ++run) {
    layers::VulkanBackend gpu(model_config(), ctx());
    gpu.set_state(m.state());
    logits.push_back(gpu.forward(batch, false).stages.back().logits);
    for (int replay = 0; replay < (run == 0 ? 2 : 1); ++replay) {
      gpu.set_state(m.state());
      gpu.set_adam_state({});
      gpu.train_step(batch, 0, loss, AdamConfig{});
      gradients.push_back(gpu.gradients());
      parameters.push_back(gpu.state().parameters);
    }
  }
  for (std::size_t i = 1; i < gradients.size(); ++i) {
    EXPECT_EQ(gradients[i], gradients[0]) << "gradients of run " << i;
    EXPECT_EQ(parameters[i], parameters[0]) << "parameters of run " << i;
  }
  for (std::size_t i = 1; i < logits.size(); ++i) EXPECT_EQ(logits[i], logits[0]);
}

// Three stages with both side channels (ratio, mutual): the stage inputs [xs, sides, residual, w].
TEST_F(VulkanTest, ThreeStagesWithSideChannelsMatchCpu) {
  ModelConfig config = model_config();
  config.iter_num = 2;
  config.net_depth = 6;  // two per stage: one block per part
  config.side_channels = 2;
  RandomModel m = random_model(config, 13);
  // As in the fixtures: shift each stage's output bias so that about half of the points get a
  // non-zero weight (else the eight-point problems are rank-deficient and E is arbitrary).
  for (int s = 0; s < config.stages(); ++s)
    m.parameters[m.tables.parameters.at(config.stage_prefix(s) + ".output.bias").offset] += 0.5;
  const Batch batch = random_batch(2, 80, 2, 808);
  layers::NetworkOptions exact;
  exact.precision = layers::Precision::kExact;
  layers::VulkanBackend gpu(config, ctx(), exact);
  reference::CpuBackend cpu(config);
  gpu.set_state(m.state());
  cpu.set_state(m.state());
  const ForwardResult c_eval = cpu.forward(batch, false);
  ASSERT_EQ(c_eval.degenerate_samples, 0) << "the drawn problem must be well posed";
  // Stage 0 to the usual tolerances; the later stages' inputs hold the unnormalized residual of
  // the previous E (amplifying float32 rounding ~10²×, see test_parity.cpp), so they are held to
  // 1e-2 — enough to catch any wiring error (a wrong channel gives errors of order 1).
  const ForwardResult g_eval = gpu.forward(batch, false);
  for (int s = 0; s < config.stages(); ++s) {
    EXPECT_LE(relative_error(g_eval.stages[s].logits, c_eval.stages[s].logits), s == 0 ? 1e-4 : 1e-2)
        << "stage " << s;
    EXPECT_LE(e_error(g_eval.stages[s].e_hat, c_eval.stages[s].e_hat), s == 0 ? 1e-3 : 1e-2)
        << "stage " << s;
  }
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  const StepReport g = gpu.train_step(batch, 0, loss, AdamConfig{});
  const StepReport c = cpu.train_step(batch, 0, loss, AdamConfig{});
  EXPECT_NEAR(g.stages[0].loss, c.stages[0].loss, 1e-4 * std::abs(c.stages[0].loss));
  EXPECT_NEAR(g.loss_total, c.loss_total, 1e-2 * std::abs(c.loss_total));
  const std::vector<float> gg = gpu.gradients(), cg = cpu.gradients();
  double largest = 0;
  for (float v : cg) largest = std::max(largest, double(std::abs(v)));
  // Stage 0's gradients (the later stages' inputs carry the epipole-sensitive residual).
  const ModelTables tables = build_model_tables(config);
  for (const TensorSpec& spec : tables.parameters.specs()) {
    if (spec.stage != 0) continue;
    const std::vector<double> a(gg.begin() + spec.offset, gg.begin() + spec.offset + spec.size);
    const std::vector<double> b(cg.begin() + spec.offset, cg.begin() + spec.offset + spec.size);
    EXPECT_LE(relative_error(a, b, 1e-3 * largest), 2e-3) << spec.name;
  }
}

// All weights zero (every logit negative): each sample's eight-point problem is degenerate; the
// GPU path gets the host's defined E and count, like the CPU reference, and a zero eight-point
// gradient (the step stays finite).
TEST_F(VulkanTest, DegenerateEightPointMatchesCpu) {
  RandomModel m = random_model(model_config(), 14);
  for (const std::string name : {"weights_init.output.bias", "weights_iter.0.output.bias"})
    m.parameters[m.tables.parameters.at(name).offset] = -1e3;
  const Batch batch = random_batch(2, 41, 0, 909);
  layers::VulkanBackend gpu(model_config(), ctx());
  reference::CpuBackend cpu(model_config());
  gpu.set_state(m.state());
  cpu.set_state(m.state());
  const ForwardResult g = gpu.forward(batch, false), c = cpu.forward(batch, false);
  EXPECT_EQ(g.degenerate_samples, 4);
  expect_forward_match(g, c);
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  const StepReport r = gpu.train_step(batch, 0, loss, AdamConfig{});
  EXPECT_FALSE(r.skipped);
  EXPECT_EQ(r.degenerate_samples, 4);
}

// Once the graphs of a shape exist, a training step allocates nothing and records nothing: the
// same buffers and graph are replayed; it takes stages + 1 submits.
TEST_F(VulkanTest, TrainStepReplaysWithoutAllocation) {
  const RandomModel m = random_model(model_config(), 11);
  layers::VulkanBackend gpu(model_config(), ctx());
  gpu.set_state(m.state());
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  gpu.train_step(random_batch(2, 50, 0, 606), 0, loss, AdamConfig{});
  const rt::AllocatorStats before = ctx().memory_stats();
  for (std::uint32_t seed : {607u, 608u}) gpu.train_step(random_batch(2, 50, 0, seed), 1, loss, AdamConfig{});
  const rt::AllocatorStats after = ctx().memory_stats();
  EXPECT_EQ(after.live_buffers, before.live_buffers);
  EXPECT_EQ(after.allocated_bytes, before.allocated_bytes);
  EXPECT_EQ(after.blocks, before.blocks);
  EXPECT_EQ(gpu.network(2, 50).train_step_submits(),
            static_cast<std::size_t>(model_config().stages() + 1));
}

// The discrete-GPU memory path (device buffers not mapped: every upload and download through
// staging) computes the same step, bit for bit, as the mapped path on the same device.
TEST_F(VulkanTest, StagedMemoryPathMatchesMapped) {
  rt::ContextOptions options = rt::ContextOptions::from_environment();
  options.validation = true;
  options.force_staging = true;
  rt::Context staged(options);
  ASSERT_FALSE(staged.device_memory_mapped());
  const RandomModel m = random_model(model_config(), 12);
  const Batch batch = random_batch(2, 45, 0, 707);
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  std::vector<std::vector<float>> parameters;
  std::vector<std::vector<double>> logits;
  for (rt::Context* c : {&ctx(), &staged}) {
    layers::VulkanBackend gpu(model_config(), *c);
    gpu.set_state(m.state());
    logits.push_back(gpu.forward(batch, false).stages.back().logits);
    gpu.train_step(batch, 0, loss, AdamConfig{});
    parameters.push_back(gpu.state().parameters);
  }
  EXPECT_EQ(logits[0], logits[1]);
  EXPECT_EQ(parameters[0], parameters[1]);
  for (const std::string& msg : staged.validation_log().take()) ADD_FAILURE() << "validation: " << msg;
}

// A NaN coordinate makes a gradient non-finite: the device's guard skips the Adam update.
TEST_F(VulkanTest, NanGradientSkipsTheUpdate) {
  const RandomModel m = random_model(model_config(), 10);
  Batch batch = random_batch(1, 40, 0, 505);
  batch.xs[5] = std::nanf("");
  layers::VulkanBackend gpu(model_config(), ctx());
  gpu.set_state(m.state());
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  const StepReport r = gpu.train_step(batch, 0, loss, AdamConfig{});
  EXPECT_TRUE(r.skipped);
  EXPECT_EQ(gpu.state().parameters, m.state().parameters);
  EXPECT_EQ(gpu.adam_state().step, 0);
}

}  // namespace
}  // namespace oanet::test
