#include "layers/matmul_shapes.h"

namespace oanet::layers {

std::vector<rt::MatmulOp> network_matmul_shapes(const ModelConfig& config, std::uint32_t points) {
  const auto c = static_cast<std::uint32_t>(config.net_channels);
  const auto k = static_cast<std::uint32_t>(config.clusters);
  return {rt::matmul_op(c, c, points, false, false),  // Y = W·X
          rt::matmul_op(c, c, points, true, false),   // dX = Wᵀ·dY
          rt::matmul_op(c, points, c, false, true),   // dW = dY·Xᵀ
          rt::matmul_op(c, c, k, false, false)};      // OAFilter's convs over the clusters
}

}  // namespace oanet::layers
