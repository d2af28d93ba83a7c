// The fast CPU network's differentiable pooling (reference::DiffPool describes its tensors and
// docs/derivations/diff_pool.md its gradient): the embedding unit fused (norm_act_conv.h), the
// softmax over the points and the product in double (pooling_softmax.h, pooling_product.h).
// Gradient contract: parameter gradients accumulate; d_in overwrites.
#pragma once
#include <vector>

#include "host/cpu/norm_chain.h"
#include "host/reference/diff_pool.h"

namespace oanet::cpu {

template <class T>
struct DiffPoolSaved {
  NormChain embed;
  std::vector<T> assignment;  // S, B×K×N, softmax over N, rounded to T
};

// |out|: B×C×K, |in|: B×C×N.
template <class T>
void diff_pool_forward(T* out, const T* in, const reference::DiffPool& layer,
                       const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                       bool training, DiffPoolSaved<T>& saved);

// |d_in|: B×C×N (overwritten), |d_out|: B×C×K, |in|: the forward input.
template <class T>
void diff_pool_backward(T* d_in, const T* d_out, const T* in, const reference::DiffPool& layer,
                        const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const DiffPoolSaved<T>& saved);

}  // namespace oanet::cpu
