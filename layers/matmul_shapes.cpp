#include "layers/matmul_shapes.h"

namespace oanet::layers {

namespace {

rt::MatmulOp product(std::uint32_t m, std::uint32_t k, std::uint32_t n, bool transpose_a,
                     bool transpose_b) {
  rt::MatmulOp op;
  op.m = m;
  op.k = k;
  op.n = n;
  op.transpose_a = transpose_a;
  op.transpose_b = transpose_b;
  return op;
}

}  // namespace

std::vector<rt::MatmulOp> network_matmul_shapes(const ModelConfig& config, std::uint32_t points) {
  const auto c = static_cast<std::uint32_t>(config.net_channels);
  const auto k = static_cast<std::uint32_t>(config.clusters);
  return {product(c, c, points, false, false),  // Y = W·X
          product(c, c, points, true, false),   // dX = Wᵀ·dY
          product(c, points, c, false, true),   // dW = dY·Xᵀ
          product(c, c, k, false, false)};      // OAFilter's convs over the clusters
}

}  // namespace oanet::layers
