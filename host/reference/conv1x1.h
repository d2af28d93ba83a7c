// 1×1 convolution with bias: out[b] = W · in[b] + bias, a per-point linear layer.
// Gradient contract: d_weight and d_bias accumulate (+=); d_in overwrites (skipped when null).
#pragma once
#include <cstdint>

namespace oanet::reference {

struct ConvShape {
  std::int64_t batch = 0;   // B
  std::int64_t c_in = 0;    // C_in
  std::int64_t c_out = 0;   // C_out
  std::int64_t points = 0;  // P
};

// |out|: B×C_out×P, |in|: B×C_in×P, |weight|: C_out×C_in row-major, |bias|: C_out.
template <class T>
void conv1x1_forward(T* out, const T* in, const T* weight, const T* bias, const ConvShape& s);

// |d_in|: B×C_in×P or null, |d_weight|: C_out×C_in, |d_bias|: C_out, |d_out|: B×C_out×P,
// |in|: the forward input.
template <class T>
void conv1x1_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* in,
                      const T* weight, const ConvShape& s);

}  // namespace oanet::reference
