// Every layer's backward against central finite differences in double on small random shapes.
// The loss is Σ r ⊙ out with a fixed random r, so d_out = r. Tolerance: 1e-6 relative error
// (max |analytic − numeric| / max |numeric|): central differences with h = 1e-6 are accurate
// to ~1e-9 here, and a wrong term in a backward gives O(1) errors. The block layers share one
// check (expect_layer_gradients): every input and every parameter of the tiny model.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "host/reference/batch_norm.h"
#include "host/reference/conv1x1.h"
#include "host/reference/instance_norm.h"
#include "host/reference/oan_block.h"
#include "host/reference/pointwise.h"
#include "tests/reference/gradient_check.h"

namespace oanet::reference {
namespace {

using test::numeric_gradient;
using test::random_vector;
using test::relative_error;
using test::weighted_sum;

constexpr double kTolerance = 1e-6;

TEST(Conv1x1, BackwardMatchesFiniteDifferencesAndAccumulates) {
  const ConvShape s{2, 3, 4, 5};
  auto in = random_vector<double>(s.batch * s.c_in * s.points, 1);
  auto weight = random_vector<double>(s.c_out * s.c_in, 2);
  auto bias = random_vector<double>(s.c_out, 3);
  const auto r = random_vector<double>(s.batch * s.c_out * s.points, 4);
  std::vector<double> out(r.size());
  auto loss = [&] {
    conv1x1_forward(out.data(), in.data(), weight.data(), bias.data(), s);
    return weighted_sum(out, r);
  };
  std::vector<double> d_in(in.size()), d_weight(weight.size(), 0.0), d_bias(bias.size(), 0.0);
  conv1x1_backward(d_in.data(), d_weight.data(), d_bias.data(), r.data(), in.data(),
                   weight.data(), s);
  EXPECT_LT(relative_error(d_in, numeric_gradient(loss, in)), kTolerance);
  EXPECT_LT(relative_error(d_weight, numeric_gradient(loss, weight)), kTolerance);
  EXPECT_LT(relative_error(d_bias, numeric_gradient(loss, bias)), kTolerance);
  // Parameter gradients accumulate, d_in overwrites: a second call doubles only the former.
  const auto once_weight = d_weight, once_in = d_in;
  conv1x1_backward(d_in.data(), d_weight.data(), d_bias.data(), r.data(), in.data(),
                   weight.data(), s);
  for (std::size_t i = 0; i < d_weight.size(); ++i) EXPECT_DOUBLE_EQ(d_weight[i], 2 * once_weight[i]);
  EXPECT_EQ(d_in, once_in);
}

TEST(InstanceNorm, NormalizesEachRowAndBackwardMatchesFiniteDifferences) {
  const FeatureShape s{2, 3, 7};
  auto in = random_vector<double>(s.size(), 5, -2.0, 3.0);
  const auto r = random_vector<double>(s.size(), 6);
  std::vector<double> out(s.size()), rstd(s.batch * s.channels);
  auto loss = [&] {
    instance_norm_forward(out.data(), rstd.data(), in.data(), s);
    return weighted_sum(out, r);
  };
  loss();
  // Each row has mean 0 and biased variance var / (var + eps) (eps 1e-3).
  for (std::int64_t row = 0; row < s.batch * s.channels; ++row) {
    double mean = 0, sq = 0;
    for (std::int64_t p = 0; p < s.points; ++p) mean += out[row * s.points + p] / s.points;
    for (std::int64_t p = 0; p < s.points; ++p) sq += out[row * s.points + p] * out[row * s.points + p];
    const double var_in = 1.0 / (rstd[row] * rstd[row]) - kInstanceNormEpsilon;
    EXPECT_NEAR(mean, 0.0, 1e-12);
    EXPECT_NEAR(sq / s.points, var_in / (var_in + kInstanceNormEpsilon), 1e-12);
  }
  std::vector<double> d_in(s.size());
  instance_norm_backward(d_in.data(), r.data(), out.data(), rstd.data(), s);
  EXPECT_LT(relative_error(d_in, numeric_gradient(loss, in)), kTolerance);
}

class BatchNormGradient : public ::testing::TestWithParam<bool> {};

TEST_P(BatchNormGradient, BackwardMatchesFiniteDifferences) {
  const bool training = GetParam();
  const FeatureShape s{3, 4, 5};
  auto in = random_vector<double>(s.size(), 7, -1.0, 2.0);
  auto weight = random_vector<double>(s.channels, 8, 0.5, 1.5);
  auto bias = random_vector<double>(s.channels, 9);
  auto running_mean = random_vector<double>(s.channels, 10);
  auto running_var = random_vector<double>(s.channels, 11, 0.5, 1.5);
  const auto r = random_vector<double>(s.size(), 12);
  std::vector<double> out(s.size()), xhat(s.size()), rstd(s.channels);
  auto loss = [&] {
    batch_norm_forward(out.data(), xhat.data(), rstd.data(), in.data(),
                       BatchNormTensors<double>{weight.data(), bias.data(), running_mean.data(),
                                                running_var.data()},
                       s, training);
    return weighted_sum(out, r);
  };
  loss();
  std::vector<double> d_in(s.size()), d_weight(s.channels, 0.0), d_bias(s.channels, 0.0);
  batch_norm_backward(d_in.data(), d_weight.data(), d_bias.data(), r.data(), xhat.data(),
                      rstd.data(), weight.data(), s, training);
  EXPECT_LT(relative_error(d_in, numeric_gradient(loss, in)), kTolerance);
  EXPECT_LT(relative_error(d_weight, numeric_gradient(loss, weight)), kTolerance);
  EXPECT_LT(relative_error(d_bias, numeric_gradient(loss, bias)), kTolerance);
}

INSTANTIATE_TEST_SUITE_P(TrainAndEval, BatchNormGradient, ::testing::Values(true, false));

TEST(BatchNorm, TrainingUpdatesRunningStatisticsWithUnbiasedVariance) {
  const FeatureShape s{2, 1, 3};
  const std::vector<double> in = {1, 2, 3, 4, 5, 9};  // one channel, six values
  const std::vector<double> weight = {1}, bias = {0};
  std::vector<double> running_mean = {0.5}, running_var = {2.0};
  std::vector<double> out(6), xhat(6), rstd(1);
  batch_norm_forward(out.data(), xhat.data(), rstd.data(), in.data(),
                     BatchNormTensors<double>{weight.data(), bias.data(), running_mean.data(),
                                              running_var.data()},
                     s, true);
  const double mean = 4.0, sq = 9 + 4 + 1 + 0 + 1 + 25;  // Σ (x − mean)²
  EXPECT_DOUBLE_EQ(running_mean[0], 0.9 * 0.5 + 0.1 * mean);
  EXPECT_DOUBLE_EQ(running_var[0], 0.9 * 2.0 + 0.1 * sq / 5);
  EXPECT_DOUBLE_EQ(rstd[0], 1.0 / std::sqrt(sq / 6 + kBatchNormEpsilon));
}

TEST(Pointwise, ConcatSplitAndTransposeRoundTrip) {
  const auto a = random_vector<double>(2 * 2 * 3, 13), b = random_vector<double>(2 * 1 * 3, 14);
  std::vector<double> cat(2 * 3 * 3), a2(a.size()), b2(b.size());
  concat_channels(cat.data(), a.data(), 2, b.data(), 1, 2, 3);
  EXPECT_EQ(cat[3 * 3 + 0], a[2 * 3 + 0]);  // sample 1 starts with a's sample 1
  EXPECT_EQ(cat[3 * 3 + 2 * 3], b[3]);
  split_channels(a2.data(), 2, b2.data(), 1, cat.data(), 2, 3);
  EXPECT_EQ(a2, a);
  EXPECT_EQ(b2, b);
  std::vector<double> t(a.size()), back(a.size());
  transpose_samples(t.data(), a.data(), FeatureShape{2, 2, 3});
  EXPECT_EQ(t[6 + 1 * 2 + 0], a[6 + 0 * 3 + 1]);  // sample 1: t[p][c] = a[c][p]
  transpose_samples(back.data(), t.data(), FeatureShape{2, 3, 2});
  EXPECT_EQ(back, a);
}

// The gradient of every input in |inputs| and of every parameter of the tiny model against
// central differences of Σ r ⊙ out. |forward| writes the output (|out_size| values) for the
// current inputs and parameters; |backward| writes the gradient of each input, in the order of
// |inputs|, for d_out = r.
using InputGradients = std::vector<std::vector<double>>;
void expect_layer_gradients(
    test::RandomModel& model, const std::vector<std::vector<double>*>& inputs,
    std::size_t out_size, const std::function<void(std::vector<double>&)>& forward,
    const std::function<void(InputGradients&, const std::vector<double>&)>& backward) {
  const auto r = random_vector<double>(out_size, 99);
  std::vector<double> out(out_size);
  auto loss = [&] {
    forward(out);
    return weighted_sum(out, r);
  };
  loss();
  std::fill(model.gradients.begin(), model.gradients.end(), 0.0);
  InputGradients d_in;
  for (const std::vector<double>* in : inputs) d_in.emplace_back(in->size());
  backward(d_in, r);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_LT(relative_error(d_in[i], numeric_gradient(loss, *inputs[i])), kTolerance)
        << "input " << i;
  }
  EXPECT_LT(relative_error(model.gradients, numeric_gradient(loss, model.parameters)), kTolerance)
      << "parameter gradients";
}

class BlockLayerGradient : public ::testing::TestWithParam<bool> {
 protected:
  bool training() const { return GetParam(); }

  // PointCN |name| (C_in → 4) of a model drawn from |seed|, on a 2×C_in×6 input drawn from
  // seed + 1.
  void expect_pointcn_gradients(const std::string& name, std::uint32_t seed, std::int64_t c_in,
                                bool has_shortcut) {
    test::RandomModel model(test::tiny_config(), seed);
    const PointCN layer = PointCN::find(model.tables, name);
    ASSERT_EQ(layer.c_in(), c_in);
    ASSERT_EQ(layer.has_shortcut, has_shortcut);
    const std::int64_t batch = 2, points = 6;
    auto in = random_vector<double>(batch * c_in * points, seed + 1);
    PointCNSaved<double> saved;
    expect_layer_gradients(
        model, {&in}, batch * 4 * points,
        [&](std::vector<double>& out) {
          pointcn_forward(out.data(), in.data(), layer, model.arenas(), batch, points, training(),
                          saved);
        },
        [&](InputGradients& d_in, const std::vector<double>& d_out) {
          pointcn_backward(d_in[0].data(), d_out.data(), in.data(), layer, model.arenas(), batch,
                           points, saved);
        });
  }
};

TEST_P(BlockLayerGradient, PointCNIdentityShortcut) {
  expect_pointcn_gradients("weights_init.l1_1.0", 20, /*c_in=*/4, /*has_shortcut=*/false);
}

// C_in = 8: the concatenation of the point features and the unpooled clusters.
TEST_P(BlockLayerGradient, PointCNConvShortcut) {
  expect_pointcn_gradients("weights_init.l1_2.0", 22, /*c_in=*/8, /*has_shortcut=*/true);
}

TEST_P(BlockLayerGradient, DiffPool) {
  test::RandomModel model(test::tiny_config(), 24);
  const DiffPool layer = DiffPool::find(model.tables, "weights_init.down1");
  const std::int64_t batch = 2, points = 7;
  auto in = random_vector<double>(batch * 4 * points, 25);
  DiffPoolSaved<double> saved;
  expect_layer_gradients(
      model, {&in}, batch * 4 * 3,
      [&](std::vector<double>& out) {
        diff_pool_forward(out.data(), in.data(), layer, model.arenas(), batch, points, training(),
                          saved);
      },
      [&](InputGradients& d_in, const std::vector<double>& d_out) {
        diff_pool_backward(d_in[0].data(), d_out.data(), in.data(), layer, model.arenas(), batch,
                           points, saved);
      });
}

// Both inputs: the pre-pool point features |up| and the cluster features |down|.
TEST_P(BlockLayerGradient, DiffUnpoolBothInputs) {
  test::RandomModel model(test::tiny_config(), 26);
  const DiffUnpool layer = DiffUnpool::find(model.tables, "weights_init.up1");
  const std::int64_t batch = 2, points = 7;
  auto up = random_vector<double>(batch * 4 * points, 27);
  auto down = random_vector<double>(batch * 4 * 3, 28);
  DiffUnpoolSaved<double> saved;
  expect_layer_gradients(
      model, {&up, &down}, batch * 4 * points,
      [&](std::vector<double>& out) {
        diff_unpool_forward(out.data(), up.data(), down.data(), layer, model.arenas(), batch,
                            points, training(), saved);
      },
      [&](InputGradients& d_in, const std::vector<double>& d_out) {
        diff_unpool_backward(d_in[0].data(), d_in[1].data(), d_out.data(), down.data(), layer,
                             model.arenas(), batch, points, saved);
      });
}

TEST_P(BlockLayerGradient, OAFilter) {
  test::RandomModel model(test::tiny_config(), 29);
  const OAFilter layer = OAFilter::find(model.tables, "weights_init.l2.0");
  const std::int64_t batch = 2;
  auto in = random_vector<double>(batch * 4 * 3, 30);
  OAFilterSaved<double> saved;
  expect_layer_gradients(
      model, {&in}, in.size(),
      [&](std::vector<double>& out) {
        oafilter_forward(out.data(), in.data(), layer, model.arenas(), batch, training(), saved);
      },
      [&](InputGradients& d_in, const std::vector<double>& d_out) {
        oafilter_backward(d_in[0].data(), d_out.data(), layer, model.arenas(), batch, saved);
      });
}

TEST_P(BlockLayerGradient, OanBlockSecondStage) {
  const ModelConfig config = test::tiny_config();
  test::RandomModel model(config, 31);
  const OanBlock block = OanBlock::find(model.tables, config, 1);
  const std::int64_t batch = 2, points = 9;
  auto in = random_vector<double>(batch * config.stage_input_channels(1) * points, 32);
  OanBlockSaved<double> saved;
  expect_layer_gradients(
      model, {&in}, batch * points,
      [&](std::vector<double>& out) {
        oan_block_forward(in.data(), block, model.arenas(), batch, points, training(), saved);
        out = saved.logits;
      },
      [&](InputGradients& d_in, const std::vector<double>& d_out) {
        oan_block_backward(d_in[0].data(), d_out.data(), in.data(), block, model.arenas(), batch,
                           points, saved);
      });
}

INSTANTIATE_TEST_SUITE_P(TrainAndEval, BlockLayerGradient, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Train" : "Eval"; });

}  // namespace
}  // namespace oanet::reference
