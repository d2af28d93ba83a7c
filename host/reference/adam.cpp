// Adam as torch.optim.Adam computes it for float32 tensors on the CPU (the single-tensor path of
// the mul_/add_/addcmul_/addcdiv_ form, PyTorch 1.x; 2.x writes the first moment with lerp_):
// scalars are evaluated in double, as Python does, and cast to float where PyTorch's kernels
// take them; the tensor arithmetic is float, rounded as those kernels round it. Checked
// bit-identical to Debian's torch 1.13 over 7 steps of 5000 parameters (docs/derivations/losses.md).
#include "host/reference/adam.h"

#include <cmath>

#include "base/error.h"

namespace oanet {
namespace {

void prepare_state(std::size_t n, AdamState& state) {
  if (state.m.empty() && state.v.empty()) {
    state.m.assign(n, 0.0f);
    state.v.assign(n, 0.0f);
  }
  OANET_CHECK(state.m.size() == n && state.v.size() == n, "adam_update: optimizer state has ",
              state.m.size(), " first and ", state.v.size(), " second moments for ", n,
              " parameters; it belongs to another model (start with an empty AdamState)");
  OANET_CHECK(state.step >= 0, "adam_update: optimizer step ", state.step, " is negative");
}

}  // namespace

void adam_update(const AdamConfig& config, const float* gradients, std::size_t n,
                 float* parameters, AdamState& state) {
  prepare_state(n, state);
  const double t = static_cast<double>(state.step + 1);
  const double bias_correction1 = 1.0 - std::pow(config.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(config.beta2, t);
  const auto beta1 = static_cast<float>(config.beta1);
  const auto m_weight = static_cast<float>(1.0 - config.beta1);
  const auto beta2 = static_cast<float>(config.beta2);
  const auto v_weight = static_cast<float>(1.0 - config.beta2);
  const auto step_size = static_cast<float>(config.lr / bias_correction1);
  const auto bias_correction2_sqrt = static_cast<float>(std::sqrt(bias_correction2));
  const auto eps = static_cast<float>(config.eps);
  float* m = state.m.data();  // n
  float* v = state.v.data();  // n
  for (std::size_t i = 0; i < n; ++i) {
    const float g = gradients[i];
    // exp_avg.mul_(β1).add_(g, alpha=1 − β1) and exp_avg_sq.mul_(β2).addcmul_(g, g, value=1 − β2)
    // round as these fused multiply-adds in PyTorch's vectorized CPU kernels.
    m[i] = std::fma(m_weight, g, m[i] * beta1);
    v[i] = std::fma(v_weight * g, g, v[i] * beta2);
    const float denominator = std::sqrt(v[i]) / bias_correction2_sqrt + eps;
    parameters[i] = parameters[i] + (-step_size * m[i]) / denominator;  // addcdiv_(value=−step)
  }
  ++state.step;
}

void adam_update(const AdamConfig& config, const std::vector<float>& gradients,
                 std::vector<float>& parameters, AdamState& state) {
  OANET_CHECK(gradients.size() == parameters.size(), "adam_update: ", gradients.size(),
              " gradients for ", parameters.size(), " parameters");
  adam_update(config, gradients.data(), parameters.size(), parameters.data(), state);
}

}  // namespace oanet
