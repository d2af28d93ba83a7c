// The fast CPU network as a whole (host/cpu/fast_network.h) against the CPU reference: the same
// model, weights and batch, every stage's logits and e_hat, the losses, every gradient and the
// running statistics; in double to the reference's own precision, in float within float
// rounding, and on the parity fixtures through the backend interface by the Vulkan fast mode's
// bounds (docs/numerics.md, "The fast CPU network").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "host/cpu/fast_cpu_backend.h"
#include "host/reference/parity.h"
#include "host/reference/parity_noise_floor.h"
#include "tests/cpu/fast_layer_check.h"
#include "tests/support/random_batch.h"

namespace oanet::cpu {
namespace {

using oanet::test::random_vector;
using oanet::test::relative_error;

// Both models from the same random state; a training step's forward, losses (at |step|) and
// backward. |compare_e_hat|: also every stage's e_hat.
template <class T>
void expect_model_matches_reference(const ModelConfig& config, std::int64_t batch,
                                    std::int64_t points, std::int64_t step, bool compare_e_hat,
                                    double tolerance_out, double tolerance_gradients) {
  reference::OanetModel<T> ref(config);
  FastModel<T> fast(config);
  const std::size_t parameters = ref.parameters().size(), buffers = ref.buffers().size();
  ref.parameters() = random_vector<T>(parameters, 60, -0.5, 0.5);
  ref.buffers() = random_vector<T>(buffers, 61, 0.5, 1.5);
  fast.parameters() = ref.parameters();
  fast.buffers() = ref.buffers();
  const auto inputs = reference::ModelInputs<T>::from_batch(
      oanet::test::random_batch(batch, points, config.side_channels, 62));
  for (bool training : {false, true}) {
    ref.forward(inputs, training);
    fast.forward(inputs, training);
    for (int s = 0; s < config.stages(); ++s) {
      EXPECT_LE(relative_error(fast.stages()[s].block.logits, ref.stages()[s].block.logits),
                tolerance_out)
          << "stage " << s << (training ? " train" : " eval");
      if (compare_e_hat) {
        EXPECT_LE(relative_error(fast.stages()[s].e_hat, ref.stages()[s].e_hat), tolerance_out)
            << "stage " << s << (training ? " train" : " eval");
      }
    }
  }
  EXPECT_LE(relative_error(fast.buffers(), ref.buffers()), tolerance_out) << "running stats";
  const LossConfig loss;
  const auto ref_losses = ref.losses(inputs, step, loss);
  const auto fast_losses = fast.losses(inputs, step, loss);
  for (int s = 0; s < config.stages(); ++s)
    EXPECT_NEAR(fast_losses[s].loss, ref_losses[s].loss,
                tolerance_out * std::abs(ref_losses[s].loss))
        << "stage " << s;
  ref.backward(inputs);
  fast.backward(inputs);
  test::expect_gradients_close(ref.tables(), fast.gradients(), ref.gradients(),
                               tolerance_gradients);
}

// Two stages, both loss terms, every output: in double the fast network is the reference's
// arithmetic in another summation order.
TEST(FastModel, DoubleEqualsTheDoubleReference) {
  ModelConfig config = test::odd_config();
  config.side_channels = 1;
  expect_model_matches_reference<double>(config, 3, 41, LossConfig{}.loss_essential_init_iter, true,
                                         1e-11, 1e-9);
}

// Float: the reference accumulates its forward products in double, the fast network its convs
// in float. On random weights the eight-point problem is too ill-conditioned for float to agree
// on e_hat (the parity fixtures are drawn until it is not, and the tests above hold e_hat in
// double), so this is one stage and the classification loss: logits, losses, running statistics
// and every gradient.
TEST(FastModel, FloatIsWithinFloatRoundingOfTheReference) {
  ModelConfig config = test::odd_config();
  config.iter_num = 0;
  config.net_depth = 4;
  expect_model_matches_reference<float>(config, 2, 64, 0, false, 2e-5, 2e-4);
}

TEST(FastCpuBackend, NamesItselfAndSkipsANonFiniteStep) {
  const ModelConfig config = test::odd_config();
  FastCpuBackend backend(config);
  EXPECT_EQ(backend.name(), "cpu fast");
  const ModelTables tables = build_model_tables(config);
  ModelState<float> state;
  state.parameters = random_vector<float>(tables.parameters.total_size(), 63, -0.5, 0.5);
  state.buffers = random_vector<float>(tables.buffers.total_size(), 64, 0.5, 1.5);
  backend.set_state(state);
  Batch batch = oanet::test::random_batch(2, 30, 0, 65);
  batch.xs[5] = std::numeric_limits<float>::quiet_NaN();
  const StepReport report = backend.train_step(batch, 20000, LossConfig{}, AdamConfig{});
  EXPECT_TRUE(report.skipped);
  EXPECT_EQ(backend.state().parameters, state.parameters);
  EXPECT_EQ(backend.adam_state().step, 0);
}

// train/losses holds precision and recall, whose step is one label (logit > 0) over a sample's
// predictions: a point whose float64 training logit lies within the network's own logits error of
// 0 may take either sign in float32 (the default fixture has one at 2.7e-5 in stage 1, against
// logits errors of ~8e-4), and then the group moves by a step no rounding rule scales. So: every
// continuous loss within |tolerance|, and every label that differs at such an undecided point.
void expect_losses_within_rule_up_to_undecided_labels(const reference::ParityFixture& fixture,
                                                      const reference::ParityRun& run,
                                                      double tolerance, double logits_error) {
  ASSERT_EQ(run.step.stages.size(), fixture.losses.size());
  for (std::size_t s = 0; s < fixture.losses.size(); ++s) {
    const StageLosses &ours = run.step.stages[s], &exact = fixture.losses[s];
    for (auto [a, b] : {std::pair(ours.classif, exact.classif), std::pair(ours.geo, exact.geo),
                        std::pair(ours.l2, exact.l2), std::pair(ours.loss, exact.loss)})
      EXPECT_LE(std::abs(a - b), tolerance * std::abs(b)) << "stage " << s;
    const std::vector<double>& want = fixture.train[s].logits;
    const std::vector<double>& got = run.train.stages[s].logits;
    ASSERT_EQ(got.size(), want.size());
    double scale = 0;
    for (double v : want) scale = std::max(scale, std::abs(v));
    int flipped = 0;
    for (std::size_t i = 0; i < want.size(); ++i) {
      if ((got[i] > 0) == (want[i] > 0)) continue;
      ++flipped;
      EXPECT_LE(std::abs(want[i]), logits_error * scale) << "stage " << s << " point " << i;
    }
    EXPECT_LE(flipped, 2) << "stage " << s;
  }
}

// The bounds of the Vulkan fast mode (tests/layers/test_parity.cpp): |strict|, every group to the
// fixture's 3× rule; otherwise to the larger of it and the group's one-ulp noise floor (the
// double reference over 3 draws of the parameters moved one ulp), where a float32 network meets
// or misses the rule by the luck of its rounding (docs/numerics.md); train/losses there as
// expect_losses_within_rule_up_to_undecided_labels says.
void expect_fixture_passes(const std::string& path, bool strict) {
  const reference::ParityFixture fixture = reference::ParityFixture::load(path);
  FastCpuBackend backend(fixture.config);
  const reference::ParityRun run = reference::run_backend_parity(backend, fixture);
  const auto groups =
      reference::compare_parity(fixture, run, reference::ParityPrecision::kFloat);
  const reference::ParityNoiseFloor floor =
      strict ? reference::ParityNoiseFloor{} : reference::parity_noise_floor(fixture, 3);
  double logits_error = 0;
  for (const reference::ParityGroup& g : groups)
    if (g.name == "train/logits") logits_error = g.error;
  for (const reference::ParityGroup& g : groups) {
    EXPECT_EQ(g.compared, g.name != "train/activations_stage0") << g.name;
    if (!g.compared) continue;
    const double bound = strict ? g.tolerance : std::max(g.tolerance, floor.largest.at(g.name));
    std::printf("  fast %-36s error %.3e  tolerance %.3e  bound %.3e  %s\n", g.name.c_str(),
                g.error, g.tolerance, bound, g.passed ? "pass" : "over 3x");
    if (!strict && g.name == "train/losses" && g.error > bound)
      expect_losses_within_rule_up_to_undecided_labels(fixture, run, g.tolerance, logits_error);
    else
      EXPECT_LE(g.error, bound) << g.name;
  }
  EXPECT_EQ(backend.state().parameters, fixture.state.parameters) << "lr 0 moved a parameter";
}

TEST(FastCpuBackend, TinyParityFixtureWithinTheFloatRule) {
  expect_fixture_passes(oanet::test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5"), true);
}

TEST(FastCpuBackend, DefaultParityFixtureWithinTheRuleOrTheNoiseFloor) {
  const std::string path =
      oanet::test::shared_path("fixtures/oanet-parity/default_seed0_B2_N1000.h5");
  if (path.empty()) GTEST_SKIP() << "../shared not present";
  expect_fixture_passes(path, false);
}

}  // namespace
}  // namespace oanet::cpu
