#include "host/train/parameter_init.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "host/data/seeded_random.h"

namespace oanet {
namespace {

// C_in of the convolution that |spec| (a conv weight or bias) belongs to.
double conv_fan_in(const TensorTable& table, const TensorSpec& spec) {
  if (spec.role == TensorRole::kConvWeight) return static_cast<double>(spec.shape[1]);
  const std::string weight_name = spec.name.substr(0, spec.name.size() - 4) + "weight";  // ".bias"
  return static_cast<double>(table.at(weight_name).shape[1]);
}

}  // namespace

ModelState<float> initial_model_state(const ModelConfig& config, std::uint64_t seed) {
  const ModelTables tables = build_model_tables(config);
  ModelState<float> state;
  state.parameters.assign(tables.parameters.total_size(), 0.0f);
  state.buffers.assign(tables.buffers.total_size(), 0.0f);
  std::mt19937_64 rng(seed);
  for (const TensorSpec& spec : tables.parameters.specs()) {
    float* values = state.parameters.data() + spec.offset;  // spec.size
    switch (spec.role) {
      case TensorRole::kConvWeight:
      case TensorRole::kConvBias: {
        const double bound = 1.0 / std::sqrt(conv_fan_in(tables.parameters, spec));
        for (std::size_t i = 0; i < spec.size; ++i)
          values[i] = static_cast<float>(uniform(rng, -bound, bound));
        break;
      }
      case TensorRole::kBnWeight:
        std::fill(values, values + spec.size, 1.0f);
        break;
      default:  // kBnBias: β = 0 (already zero)
        break;
    }
  }
  for (const TensorSpec& spec : tables.buffers.specs()) {
    if (spec.role != TensorRole::kRunningVar) continue;  // running_mean stays 0
    std::fill(state.buffers.begin() + static_cast<std::ptrdiff_t>(spec.offset),
              state.buffers.begin() + static_cast<std::ptrdiff_t>(spec.offset + spec.size), 1.0f);
  }
  return state;
}

}  // namespace oanet
