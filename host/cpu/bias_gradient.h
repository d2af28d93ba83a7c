// The gradient of a conv's bias: Σ over the batch and the points of dL/dY, per output channel.
#pragma once
#include <cstdint>

namespace oanet::cpu {

// |d_bias| (C) += Σ_b Σ_p |d_out|[b, c, p], |d_out| B×C×P; each channel's sum in double.
template <class T>
void add_bias_gradient(T* d_bias, const T* d_out, std::int64_t batch, std::int64_t channels,
                       std::int64_t points);

}  // namespace oanet::cpu
