// The fast CPU network's OAFilter (reference::OAFilter describes its tensors and
// docs/derivations/oafilter.md its gradient): three fused units (norm_act_conv.h), the
// cluster-mixing one and the last adding their residuals as they write their outputs. It keeps
// the transposed inputs of its second and third units, which the backward recomputes from.
// Gradient contract: parameter gradients accumulate; d_in overwrites.
#pragma once
#include <vector>

#include "host/cpu/norm_chain.h"
#include "host/reference/oafilter.h"

namespace oanet::cpu {

template <class T>
struct OAFilterSaved {
  NormChain unit1, unit2, unit3;
  std::vector<T> mixing_in;  // B×K×C, unit1's output transposed: unit2's input
  std::vector<T> unit3_in;   // B×C×K, (mixing_in + unit2's output) transposed
};

// |out|, |in|: B×C×K.
template <class T>
void oafilter_forward(T* out, const T* in, const reference::OAFilter& layer,
                      const reference::Arenas<T>& arenas, std::int64_t batch, bool training,
                      OAFilterSaved<T>& saved);

// |d_in| (overwritten), |d_out|, |in| (the forward input): B×C×K.
template <class T>
void oafilter_backward(T* d_in, const T* d_out, const T* in, const reference::OAFilter& layer,
                       const reference::Arenas<T>& arenas, std::int64_t batch,
                       const OAFilterSaved<T>& saved);

}  // namespace oanet::cpu
