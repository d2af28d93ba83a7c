// Adam with torch.optim.Adam's semantics: bias correction, eps added to √v̂, lazy state.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "host/core/error.h"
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
  for (int step = 0; step < 3; ++step) adam_update(config, std::vector<float>{1e-10f}, params, state);
  double theta = 0, m = 0, v = 0;
  for (int t = 1; t <= 3; ++t) {
    m = 0.9 * m + 0.1 * 1e-10;
    v = 0.999 * v + 0.001 * 1e-20;
    theta -= (m / (1 - std::pow(0.9, t))) / (std::sqrt(v / (1 - std::pow(0.999, t))) + 1e-8);
  }
  EXPECT_NEAR(params[0], theta, 1e-6 * std::abs(theta));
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
