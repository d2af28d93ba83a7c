// The weights of an untrained OANet: PyTorch's default initialization, which the published code
// keeps (oanet-implementation.md §1.9), drawn from a seed so a run is reproducible.
//   conv weight C_out×C_in×1×1: kaiming_uniform(a = √5) = U(±1/√C_in)
//   conv bias   C_out:          U(±1/√C_in)
//   BatchNorm   γ = 1, β = 0, running_mean = 0, running_var = 1, num_batches_tracked = 0
#pragma once
#include <cstdint>

#include "host/core/config.h"
#include "host/core/parameters.h"

namespace oanet {

// The draws follow the tensor table's order, element by element, from std::mt19937_64(|seed|)
// (seeded_random.h), so the result does not depend on the standard library.
ModelState<float> initial_model_state(const ModelConfig& config, std::uint64_t seed);

}  // namespace oanet
