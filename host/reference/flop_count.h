// Floating-point operations of one pass of the model, counted analytically per layer from the
// configuration (for `oanet bench model`). A matrix product m×k · k×n counts 2·m·n·k; the
// per-element work of the other layers counts as stated in flop_count.cpp (InstanceNorm /
// BatchNorm ~ 5 forward and 8 backward per value, ReLU 1, softmax 4 forward and 3 backward, the
// residual add 1). The host eight-point step (a 9×9 Gram per sample, 81·2·N) is included; the
// 9×9 eigensolver and the losses are not (they are O(B) and O(B·400)).
#pragma once
#include <cstdint>

#include "host/core/config.h"

namespace oanet::reference {

struct ModelFlops {
  double forward = 0;   // one training-mode forward (eval mode differs only in the norm statistics)
  double backward = 0;  // the backward of that forward, to every parameter
};

ModelFlops count_model_flops(const ModelConfig& config, std::int64_t batch, std::int64_t points);

}  // namespace oanet::reference
