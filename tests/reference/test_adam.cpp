// Adam with torch.optim.Adam's semantics: bias correction, eps added to √v̂, lazy state.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/reference/adam.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

TEST(Adam, FirstStepMovesByLearningRateTimesSign) {
  // t = 1: m̂ = g, v̂ = g², so Δθ = −lr · g/(|g| + eps).
  std::vector<float> params = {1.0f, -2.0f, 0.5f, 3.0f};
  const std::vector<float> grads = {0.3f, -4.0f, 1e-9f, 0.0f};
  AdamState state;
  const AdamConfig config;
  adam_update(config, grads, params, state);
  EXPECT_EQ(state.step, 1);
  const double expected[4] = {1.0 - 1e-3 * 0.3 / (0.3 + 1e-8), -2.0 + 1e-3 * 4 / (4 + 1e-8),
                              0.5 - 1e-3 * 1e-9 / (1e-9 + 1e-8), 3.0};
  // float32 storage: one rounding of θ, relative 1e-7.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(params[i], expected[i], 1e-7 * std::abs(expected[i]));
}

TEST(Adam, TrajectoryMatchesFormulaInDouble) {
  const std::size_t n = 64;
  std::vector<float> params = test::random_vector<float>(n, 1);
  std::vector<double> theta(params.begin(), params.end()), m(n, 0.0), v(n, 0.0);
  AdamState state;
  AdamConfig config;
  config.lr = 1e-2;
  for (int step = 1; step <= 30; ++step) {
    const std::vector<float> grads = test::random_vector<float>(n, 100 + step, -2.0, 2.0);
    adam_update(config, grads, params, state);
    for (std::size_t i = 0; i < n; ++i) {
      const double g = grads[i];
      m[i] = 0.9 * m[i] + 0.1 * g;
      v[i] = 0.999 * v[i] + 0.001 * g * g;
      const double m_hat = m[i] / (1 - std::pow(0.9, step));
      const double v_hat = v[i] / (1 - std::pow(0.999, step));
      theta[i] -= config.lr * m_hat / (std::sqrt(v_hat) + 1e-8);
    }
  }
  EXPECT_EQ(state.step, 30);
  // 30 float32 updates of size ~lr against the exact recurrence: relative 1e-5 of max|θ|.
  EXPECT_LT(test::relative_error(params, theta), 1e-5);
  std::vector<double> v_float(state.v.begin(), state.v.end());
  EXPECT_LT(test::relative_error(v_float, v), 1e-5);
}

TEST(Adam, EpsIsAddedToTheBiasCorrectedRoot) {
  // A gradient far below eps distinguishes √v̂ + eps from √(v̂ + eps) and from √v + eps.
  std::vector<float> params = {0.0f};
  AdamState state;
  AdamConfig config;
  config.lr = 1.0;
  const std::vector<float> tiny_gradient = {1e-10f};
  for (int step = 0; step < 3; ++step) adam_update(config, tiny_gradient, params, state);
  double theta = 0, m = 0, v = 0;
  for (int t = 1; t <= 3; ++t) {
    m = 0.9 * m + 0.1 * 1e-10;
    v = 0.999 * v + 0.001 * 1e-20;
    theta -= (m / (1 - std::pow(0.9, t))) / (std::sqrt(v / (1 - std::pow(0.999, t))) + 1e-8);
  }
  EXPECT_NEAR(params[0], theta, 1e-6 * std::abs(theta));
}

TEST(Adam, MatchesTorchBitForBit) {
  // torch.optim.Adam(lr=1e-3) on CPU (Debian's torch 1.13), 12 float32 parameters, 4 steps with
  // gradients from 1e-9 to 1e3, printed with float.hex(): every bit of θ, m and v must agree.
  const std::vector<float> theta0 = {
      0x1.9b470p-1f, 0x1.660f0cp-3f, 0x1.6c744cp-4f, -0x1.3a394p-1f, 0x1.7a539ep-5f,
      -0x1.5e463cp+0f, 0x1.59985p-2f, 0x1.02d87ep+0f, -0x1.6f67eap+0f, 0x1.f471fp-1f,
      0x1.0b4a22p-1f, 0x1.3ce81cp+0f};
  const std::vector<std::vector<float>> gradients = {
      {-0x1.db56a4p-31f, 0x1.4101bap-22f, 0x1.b79528p-12f, -0x1.471554p-4f, 0x1.287394p+3f,
       0x1.46456p+6f, 0x1.95a8aap-5f, -0x1.aebf42p-10f, -0x1.1c5ba2p-14f, -0x1.0f21aap+0f,
       0x1.75d92cp+9f, 0x1.485d98p-29f},
      {-0x1.af2c78p-32f, 0x1.463c18p-23f, -0x1.364efep-10f, 0x1.1197bap-1f, -0x1.d053c8p+3f,
       -0x1.f77fccp+5f, 0x1.f9fcc6p-7f, -0x1.450bbp-9f, 0x1.7c6ca2p-15f, 0x1.8c336cp-7f,
       0x1.4f8246p+10f, 0x1.f65734p-27f},
      {0x1.df9066p-32f, 0x1.1100a4p-20f, -0x1.1f60fep-9f, 0x1.b2da6cp-3f, -0x1.2ca394p+3f,
       -0x1.02dcd4p+5f, -0x1.b00274p-4f, 0x1.0def1p-7f, -0x1.ba1f2ap-15f, 0x1.9f1776p-1f,
       -0x1.924bdap+9f, -0x1.68ccap-27f},
      {-0x1.e242eep-34f, 0x1.7afee6p-22f, -0x1.d24dep-12f, -0x1.e6d998p-1f, -0x1.1fb536p-1f,
       -0x1.1fe93cp+7f, -0x1.f0f64ap-4f, 0x1.66b3dep-7f, -0x1.9fcf9cp-15f, 0x1.83eb08p-1f,
       -0x1.538cf8p+9f, 0x1.2040cap-27f},
  };
  const std::vector<float> theta = {
      0x1.9b5e36p-1f, 0x1.5ee46ep-3f, 0x1.70308ap-4f, -0x1.3a4a08p-1f, 0x1.7bb762p-5f,
      -0x1.5e60fcp+0f, 0x1.5890f6p-2f, 0x1.031b6ap+0f, -0x1.6ed9dep+0f, 0x1.f529f6p-1f,
      0x1.0a0d04p-1f, 0x1.3caddep+0f};
  const std::vector<float> m = {
      -0x1.24803p-34f, 0x1.5996b6p-23f, -0x1.4209a2p-12f, -0x1.3b8684p-5f, -0x1.66d6ccp+0f,
      -0x1.0759b2p+4f, -0x1.12abb6p-6f, 0x1.8d416ep-10f, -0x1.70117ap-17f, 0x1.28f6d8p-4f,
      0x1.6e375p+4f, 0x1.58382ap-30f};
  const std::vector<float> v = {
      0x1.4cb9eap-70f, 0x1.6e0e3p-50f, 0x1.c3bef2p-28f, 0x1.45331ap-10f, 0x1.8967dap-2f,
      0x1.02d88cp+5f, 0x1.de6d02p-16f, 0x1.a5e116p-23f, 0x1.a189d4p-37f, 0x1.33e86p-9f,
      0x1.b0d77ep+11f, 0x1.d7b244p-62f};
  std::vector<float> params = theta0;
  AdamState state;
  for (const std::vector<float>& g : gradients) adam_update(AdamConfig{}, g, params, state);
  EXPECT_EQ(params, theta);
  EXPECT_EQ(state.m, m);
  EXPECT_EQ(state.v, v);
}

TEST(Adam, RejectsStateOfAnotherModel) {
  std::vector<float> params(4, 0.0f);
  AdamState state;
  state.m.assign(3, 0.0f);
  state.v.assign(3, 0.0f);
  EXPECT_THROW(adam_update(AdamConfig{}, std::vector<float>(4, 1.0f), params, state), Error);
  AdamState fresh;
  EXPECT_THROW(adam_update(AdamConfig{}, std::vector<float>(5, 1.0f), params, fresh), Error);
}

}  // namespace
}  // namespace oanet
