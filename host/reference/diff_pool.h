// Differentiable pooling of N points into K clusters (diff_pool):
//   embed = unit(in)  (InstanceNorm → BatchNorm → ReLU → 1×1 conv C → K), B×K×N
//   S     = softmax(embed) over the points (each cluster's row sums to 1)
//   out[b] = in[b] · S[b]ᵀ  — the *un-normalized* input, C×N · N×K = C×K.
// Gradient contract: parameter gradients accumulate; d_in overwrites.
// Derivation: docs/derivations/diff_pool.md.
#pragma once
#include <string>
#include <vector>

#include "host/reference/norm_act_conv.h"

namespace oanet::reference {

struct DiffPool {
  NormActConv embed;  // conv.1 (BN C), conv.3 (C → K)
  static DiffPool find(const ModelTables& tables, const std::string& name);
  std::int64_t channels() const { return embed.conv.c_in; }
  std::int64_t clusters() const { return embed.conv.c_out; }
};

template <class T>
struct DiffPoolSaved {
  NormActConvSaved<T> embed;
  std::vector<T> assignment;  // S, B×K×N, softmax over N
};

// |out|: B×C×K, |in|: B×C×N.
template <class T>
void diff_pool_forward(T* out, const T* in, const DiffPool& layer, const Arenas<T>& arenas,
                       std::int64_t batch, std::int64_t points, bool training,
                       DiffPoolSaved<T>& saved);

// |d_in|: B×C×N (overwritten), |d_out|: B×C×K, |in|: the forward input.
template <class T>
void diff_pool_backward(T* d_in, const T* d_out, const T* in, const DiffPool& layer,
                        const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const DiffPoolSaved<T>& saved);

}  // namespace oanet::reference
