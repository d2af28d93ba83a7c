// PointCN(C_in → C_out): out = unit_b(unit_a(in)) + shortcut(in), each unit
// InstanceNorm → BatchNorm → ReLU → 1×1 conv; the shortcut is a 1×1 conv when C_in ≠ C_out, else
// the identity. No activation after the addition (pre-activation ResNet).
// Gradient contract: parameter gradients accumulate; d_in overwrites.
#pragma once
#include <string>
#include <vector>

#include "host/reference/norm_act_conv.h"

namespace oanet::reference {

struct PointCN {
  NormActConv first;   // conv.1 (BN C_in), conv.3 (C_in → C_out)
  NormActConv second;  // conv.5 (BN C_out), conv.7 (C_out → C_out)
  bool has_shortcut = false;
  ConvSlots shortcut;  // shot_cut (C_in → C_out), when has_shortcut
  static PointCN find(const ModelTables& tables, const std::string& name);
  std::int64_t c_in() const { return first.conv.c_in; }
  std::int64_t c_out() const { return second.conv.c_out; }
};

template <class T>
struct PointCNSaved {
  NormActConvSaved<T> first, second;
  std::vector<T> hidden;  // B×C_out×N, output of the first unit
};

// |out|: B×C_out×N, |in|: B×C_in×N.
template <class T>
void pointcn_forward(T* out, const T* in, const PointCN& layer, const Arenas<T>& arenas,
                     std::int64_t batch, std::int64_t points, bool training,
                     PointCNSaved<T>& saved);

// |d_in|: B×C_in×N (overwritten), |d_out|: B×C_out×N, |in|: the forward input.
template <class T>
void pointcn_backward(T* d_in, const T* d_out, const T* in, const PointCN& layer,
                      const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                      const PointCNSaved<T>& saved);

}  // namespace oanet::reference
