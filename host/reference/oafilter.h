// Order-aware filtering of the K cluster features (OAFilter(C, K)), in B×C×K:
//   h   = unit1(in)                          IN → BN(C) → ReLU → conv C×C, B×C×K
//   t   = hᵀ per sample                      B×K×C: clusters become the channel axis
//   t  += unit2(t)                           BN(K) (statistics over B×C) → ReLU → conv K×K:
//                                            mixes clusters, independently per feature
//   out = unit3(tᵀ) + in                     IN (over the K clusters) → BN(C) → ReLU → conv C×C
// Gradient contract: parameter gradients accumulate; d_in overwrites.
// Derivation: docs/derivations/oafilter.md.
#pragma once
#include <string>
#include <vector>

#include "host/reference/norm_act_conv.h"

namespace oanet::reference {

struct OAFilter {
  NormActConv unit1;  // conv1.1 (BN C), conv1.3 (C → C)
  NormActConv unit2;  // conv2.0 (BN K), conv2.2 (K → K), no InstanceNorm
  NormActConv unit3;  // conv3.2 (BN C), conv3.4 (C → C)
  static OAFilter find(const ModelTables& tables, const std::string& name);
  std::int64_t channels() const { return unit1.conv.c_in; }
  std::int64_t clusters() const { return unit2.conv.c_in; }
};

template <class T>
struct OAFilterSaved {
  NormActConvSaved<T> unit1, unit2, unit3;
};

// |out|, |in|: B×C×K.
template <class T>
void oafilter_forward(T* out, const T* in, const OAFilter& layer, const Arenas<T>& arenas,
                      std::int64_t batch, bool training, OAFilterSaved<T>& saved);

// |d_in| (overwritten), |d_out|: B×C×K.
template <class T>
void oafilter_backward(T* d_in, const T* d_out, const OAFilter& layer, const Arenas<T>& arenas,
                       std::int64_t batch, const OAFilterSaved<T>& saved);

}  // namespace oanet::reference
