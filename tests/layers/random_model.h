// A randomly drawn small OANet for the GPU-versus-CPU tests: parameters and BatchNorm running
// statistics in the layout of build_model_tables, drawn so that every BatchNorm matters (γ away
// from 1, β and the running statistics away from 0) and activations stay O(1).
#pragma once
#include <cmath>
#include <random>
#include <vector>

#include "host/core/parameters.h"

namespace oanet::test {

struct RandomModel {
  ModelConfig config;
  ModelTables tables;
  std::vector<double> parameters, buffers;
  std::vector<float> parameters_f() const { return {parameters.begin(), parameters.end()}; }
  std::vector<float> buffers_f() const { return {buffers.begin(), buffers.end()}; }
  // As a backend's state, with a BatchNorm step count other than 0 (so it is carried).
  ModelState<float> state() const { return {parameters_f(), buffers_f(), 3}; }
};

// The whole-model tests' OANet: 2 stages of depth 4 (two blocks per part), C = 16, K = 9 (not a
// power of two).
inline ModelConfig small_model_config(int side_channels = 0) {
  ModelConfig c;
  c.net_channels = 16;
  c.clusters = 9;
  c.net_depth = 8;
  c.iter_num = 1;
  c.side_channels = side_channels;
  return c;
}

inline RandomModel random_model(const ModelConfig& config, std::uint32_t seed) {
  RandomModel m{config, build_model_tables(config), {}, {}};
  std::mt19937 rng(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  m.parameters.resize(m.tables.parameters.total_size());
  for (const TensorSpec& s : m.tables.parameters.specs()) {
    const double fan_in = s.shape.size() > 1 ? double(s.shape[1]) : 1.0;
    for (std::size_t i = 0; i < s.size; ++i) {
      double v = 0;
      switch (s.role) {
        case TensorRole::kConvWeight: v = uniform(-1.0, 1.0) * std::sqrt(3.0 / fan_in); break;
        case TensorRole::kConvBias: v = uniform(-0.3, 0.3); break;
        case TensorRole::kBnWeight: v = uniform(0.6, 1.4); break;
        default: v = uniform(-0.3, 0.3); break;
      }
      m.parameters[s.offset + i] = v;
    }
  }
  m.buffers.resize(m.tables.buffers.total_size());
  for (const TensorSpec& s : m.tables.buffers.specs()) {
    for (std::size_t i = 0; i < s.size; ++i) {
      m.buffers[s.offset + i] =
          s.role == TensorRole::kRunningVar ? uniform(0.5, 2.0) : uniform(-0.3, 0.3);
    }
  }
  // Round through float so the CPU reference in double sees exactly the GPU's parameters.
  for (double& v : m.parameters) v = double(float(v));
  for (double& v : m.buffers) v = double(float(v));
  return m;
}

}  // namespace oanet::test
