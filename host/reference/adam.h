// Adam over the flat parameter arena, with torch.optim.Adam's semantics (weight_decay 0, no
// amsgrad; oanet-implementation.md §3.6). Derivation: docs/derivations/losses.md.
#pragma once
#include <cstddef>
#include <vector>

#include "host/core/model_api.h"

namespace oanet {

// One update with gradients |gradients| (n) of |parameters| (n), in place. |state|.m and .v are
// zero-initialized to n on the first step (empty), as PyTorch creates them lazily; any other size
// is an error naming both sizes. state.step counts the updates applied (PyTorch's "step").
// Per element, with t = state.step + 1, in float in PyTorch's order of operations:
//   m ← β1 m + (1 − β1) g;  v ← β2 v + (1 − β2) g²;
//   θ ← θ + (−lr / (1 − β1ᵗ)) · m / (√v / √(1 − β2ᵗ) + eps).
void adam_update(const AdamConfig& config, const float* gradients, std::size_t n,
                 float* parameters, AdamState& state);

// The same over whole arenas; the sizes must match.
void adam_update(const AdamConfig& config, const std::vector<float>& gradients,
                 std::vector<float>& parameters, AdamState& state);

}  // namespace oanet
