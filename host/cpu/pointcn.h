// The fast CPU network's PointCN (reference::PointCN describes its tensors): two fused units
// (norm_act_conv.h), the second adding the shortcut (the identity, or a 1×1 conv computed into
// the output first) as it writes its output.
// Gradient contract: parameter gradients accumulate; d_in overwrites.
#pragma once
#include <vector>

#include "host/cpu/norm_chain.h"
#include "host/reference/pointcn.h"

namespace oanet::cpu {

template <class T>
struct PointCNSaved {
  NormChain first, second;
  std::vector<T> hidden;  // B×C_out×N, output of the first unit
};

// |out|: B×C_out×N, |in|: B×C_in×N.
template <class T>
void pointcn_forward(T* out, const T* in, const reference::PointCN& layer,
                     const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                     bool training, PointCNSaved<T>& saved);

// |d_in|: B×C_in×N (overwritten), |d_out|: B×C_out×N, |in|: the forward input.
template <class T>
void pointcn_backward(T* d_in, const T* d_out, const T* in, const reference::PointCN& layer,
                      const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                      const PointCNSaved<T>& saved);

}  // namespace oanet::cpu
