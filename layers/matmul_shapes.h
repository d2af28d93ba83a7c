// The products the network records, as the shapes the matmul is tuned on (runtime/matmul_tuner.h):
// the runtime knows no network, so the layers say what they will ask of it.
#pragma once
#include <cstdint>
#include <vector>

#include "host/core/config.h"
#include "runtime/matmul.h"

namespace oanet::layers {

// For |config| at one sample of |points| points: the point-wise conv forward (C×C×N, A·B), its
// input and weight gradients (Aᵀ·B and A·Bᵀ), and OAFilter's conv over the K clusters (C×C×K).
std::vector<rt::MatmulOp> network_matmul_shapes(const ModelConfig& config, std::uint32_t points);

}  // namespace oanet::layers
