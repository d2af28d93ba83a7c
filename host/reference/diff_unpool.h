// Order-aware differentiable unpooling of K clusters back to N points (diff_unpool):
//   embed = unit(in_up)  (InstanceNorm → BatchNorm → ReLU → 1×1 conv C → K) from the pre-pool
//           point features x1_1, B×K×N
//   S     = softmax(embed) over the clusters (each point's column sums to 1)
//   out[b] = in_down[b] · S[b]  — C×K · K×N = C×N.
// Gradient contract: parameter gradients accumulate; d_up and d_down overwrite.
// Derivation: docs/derivations/diff_unpool.md.
#pragma once
#include <string>
#include <vector>

#include "host/reference/norm_act_conv.h"

namespace oanet::reference {

struct DiffUnpool {
  NormActConv embed;  // conv.1 (BN C), conv.3 (C → K)
  static DiffUnpool find(const ModelTables& tables, const std::string& name);
  std::int64_t channels() const { return embed.conv.c_in; }
  std::int64_t clusters() const { return embed.conv.c_out; }
};

template <class T>
struct DiffUnpoolSaved {
  NormActConvSaved<T> embed;
  std::vector<T> assignment;  // S, B×K×N, softmax over K
};

// |out|: B×C×N, |in_up|: B×C×N, |in_down|: B×C×K.
template <class T>
void diff_unpool_forward(T* out, const T* in_up, const T* in_down, const DiffUnpool& layer,
                         const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                         bool training, DiffUnpoolSaved<T>& saved);

// |d_up|: B×C×N, |d_down|: B×C×K (both overwritten), |d_out|: B×C×N, |in_down|: forward input.
template <class T>
void diff_unpool_backward(T* d_up, T* d_down, const T* d_out, const T* in_down,
                          const DiffUnpool& layer, const Arenas<T>& arenas, std::int64_t batch,
                          std::int64_t points, const DiffUnpoolSaved<T>& saved);

}  // namespace oanet::reference
