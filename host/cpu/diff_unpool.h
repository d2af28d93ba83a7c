// The fast CPU network's differentiable unpooling (reference::DiffUnpool describes its tensors
// and docs/derivations/diff_unpool.md its gradient): the embedding unit fused
// (norm_act_conv.h), the softmax over the clusters and the product in double
// (pooling_softmax.h, pooling_product.h).
// Gradient contract: parameter gradients accumulate; d_up and d_down overwrite.
#pragma once
#include <vector>

#include "host/cpu/norm_chain.h"
#include "host/reference/diff_unpool.h"

namespace oanet::cpu {

template <class T>
struct DiffUnpoolSaved {
  NormChain embed;
  std::vector<T> assignment;  // S, B×K×N, softmax over K, rounded to T
};

// |out|: B×C×N, |in_up|: B×C×N, |in_down|: B×C×K.
template <class T>
void diff_unpool_forward(T* out, const T* in_up, const T* in_down,
                         const reference::DiffUnpool& layer, const reference::Arenas<T>& arenas,
                         std::int64_t batch, std::int64_t points, bool training,
                         DiffUnpoolSaved<T>& saved);

// |d_up|: B×C×N, |d_down|: B×C×K (both overwritten), |d_out|: B×C×N; |in_up|, |in_down|: the
// forward's inputs.
template <class T>
void diff_unpool_backward(T* d_up, T* d_down, const T* d_out, const T* in_up, const T* in_down,
                          const reference::DiffUnpool& layer, const reference::Arenas<T>& arenas,
                          std::int64_t batch, std::int64_t points, const DiffUnpoolSaved<T>& saved);

}  // namespace oanet::cpu
