// The pre-activation unit every OANet block is made of: [InstanceNorm →] BatchNorm → ReLU →
// 1×1 conv. PointCN uses two (with InstanceNorm), diff_pool/diff_unpool one each for the
// embedding, the OAFilter three (its cluster-mixing one without InstanceNorm).
// Gradient contract: parameter gradients accumulate into arenas.gradients; d_in overwrites.
#pragma once
#include <string>
#include <vector>

#include "host/reference/feature_map.h"
#include "host/reference/parameter_slots.h"

namespace oanet::reference {

struct NormActConv {
  bool instance_norm = true;
  BatchNormSlots bn;  // C_in channels
  ConvSlots conv;     // C_in → C_out
  static NormActConv find(const ModelTables& tables, const std::string& bn_name,
                          const std::string& conv_name, bool instance_norm);
};

// What backward reads; sized by forward.
template <class T>
struct NormActConvSaved {
  bool training = false;
  std::vector<T> normalized;  // B×C_in×P, InstanceNorm output (empty without InstanceNorm)
  std::vector<T> in_rstd;     // B×C_in
  std::vector<T> bn_xhat;     // B×C_in×P
  std::vector<T> bn_rstd;     // C_in
  std::vector<T> activated;   // B×C_in×P, ReLU output = conv input
};

// |out|: B×C_out×P, |in|: B×C_in×P. Training mode updates the BatchNorm running statistics.
template <class T>
void norm_act_conv_forward(T* out, const T* in, const NormActConv& layer, const Arenas<T>& arenas,
                           std::int64_t batch, std::int64_t points, bool training,
                           NormActConvSaved<T>& saved);

// |d_in|: B×C_in×P (overwritten), |d_out|: B×C_out×P.
template <class T>
void norm_act_conv_backward(T* d_in, const T* d_out, const NormActConv& layer,
                            const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                            const NormActConvSaved<T>& saved);

}  // namespace oanet::reference
