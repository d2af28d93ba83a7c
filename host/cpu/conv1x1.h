// The fast CPU network's plain 1×1 convolutions (a block's input conv, PointCN's shortcut; the
// logits conv's backward): out[b] = W · in[b] + bias by sgemm (dgemm in double), accumulated in T.
// Gradient contract: d_weight and d_bias accumulate (+=); d_in is overwritten, or added to.
#pragma once
#include "host/reference/conv1x1.h"

namespace oanet::cpu {

// |out|: B×C_out×P, |in|: B×C_in×P, |weight|: C_out×C_in row-major, |bias|: C_out.
template <class T>
void conv1x1_forward(T* out, const T* in, const T* weight, const T* bias,
                     const reference::ConvShape& s);

// |d_in|: B×C_in×P or null (skipped), overwritten, or added to with |add_to_d_in|.
template <class T>
void conv1x1_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* in, const T* weight,
                      const reference::ConvShape& s, bool add_to_d_in = false);

}  // namespace oanet::cpu
