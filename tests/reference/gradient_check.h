// Central finite differences in double for the reference's gradient checks.
#pragma once
#include <functional>
#include <vector>

#include "host/core/parameters.h"
#include "host/reference/parameter_slots.h"
#include "tests/support/compare.h"

namespace oanet::test {

// d loss / d x_i by (loss(x + h) − loss(x − h)) / 2h for every entry of |x|, restored after.
inline std::vector<double> numeric_gradient(const std::function<double()>& loss,
                                            std::vector<double>& x, double h = 1e-6) {
  std::vector<double> grad(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + h;
    const double plus = loss();
    x[i] = keep - h;
    const double minus = loss();
    x[i] = keep;
    grad[i] = (plus - minus) / (2 * h);
  }
  return grad;
}

// Σ_i r_i · y_i: a loss whose gradient with respect to y is the fixed random |r|.
inline double weighted_sum(const std::vector<double>& y, const std::vector<double>& r) {
  double sum = 0;
  for (std::size_t i = 0; i < y.size(); ++i) sum += y[i] * r[i];
  return sum;
}

// The three arenas of a small model with seeded random parameters and positive running variances.
struct RandomModel {
  ModelTables tables;
  std::vector<double> parameters, gradients, buffers;

  RandomModel(const ModelConfig& config, std::uint32_t seed)
      : tables(build_model_tables(config)),
        parameters(random_vector<double>(tables.parameters.total_size(), seed, -0.8, 0.8)),
        gradients(tables.parameters.total_size(), 0.0),
        buffers(random_vector<double>(tables.buffers.total_size(), seed + 1, 0.5, 1.5)) {}

  reference::Arenas<double> arenas() {
    return {parameters.data(), gradients.data(), buffers.data()};
  }
};

// A model config small enough for finite differences over every parameter: C = 4, K = 3,
// one PointCN / OAFilter per part.
inline ModelConfig tiny_config() {
  ModelConfig config;
  config.net_channels = 4;
  config.clusters = 3;
  config.net_depth = 4;
  config.iter_num = 1;
  return config;
}

}  // namespace oanet::test
