#include "host/cpu/norm_act_conv.h"

#include <algorithm>
#include <vector>

#include "base/error.h"
#include "host/cpu/bias_gradient.h"
#include "host/cpu/blas.h"
#include "host/cpu/scratch.h"

namespace oanet::cpu {
namespace {

template <class T>
reference::BatchNormTensors<T> bn_tensors(const reference::BatchNormSlots& slots,
                                          const reference::Arenas<T>& arenas) {
  return {arenas.parameters + slots.weight, arenas.parameters + slots.bias,
          arenas.buffers + slots.running_mean, arenas.buffers + slots.running_var};
}

}  // namespace

template <class T>
void norm_act_conv_forward(T* out, const T* in, const reference::NormActConv& layer,
                           const reference::Arenas<T>& arenas, std::int64_t batch,
                           std::int64_t points, bool training, NormChain& chain,
                           const T* residual, std::int64_t block_columns) {
  OANET_CHECK(block_columns > 0, "norm_act_conv_forward: block_columns must be positive");
  const std::int64_t c_in = layer.conv.c_in, c_out = layer.conv.c_out;
  const FeatureShape s{batch, c_in, points};
  norm_chain_statistics(chain, in, s, layer.instance_norm, bn_tensors(layer.bn, arenas), training);
  const T* weight = arenas.parameters + layer.conv.weight;  // C_out×C_in
  const T* bias = arenas.parameters + layer.conv.bias;
  const std::int64_t width = std::min(block_columns, points);
  Scratch<T> block(c_in * width);  // the chain's output, C_in × width
  T* a = block.data();
  for (std::int64_t b = 0; b < batch; ++b) {
    T* y = out + b * c_out * points;
    const T* res = residual ? residual + b * c_out * points : nullptr;
    for (std::int64_t first = 0; first < points; first += width) {
      const std::int64_t cols = std::min(width, points - first);
      norm_chain_apply(a, cols, in, chain, s, b, first, cols);
      // The block's outputs start as bias (+ residual); the product is added to them.
      for (std::int64_t o = 0; o < c_out; ++o) {
        T* row = y + o * points + first;
        const T* res_row = res ? res + o * points + first : nullptr;
        for (std::int64_t j = 0; j < cols; ++j) row[j] = bias[o] + (res_row ? res_row[j] : T(0));
      }
      gemm(Op::kNone, Op::kNone, c_out, cols, c_in, T(1), weight, c_in, a, cols, T(1), y + first,
           points);
    }
  }
}

template <class T>
void norm_act_conv_backward(T* d_in, const T* d_out, const T* in,
                            const reference::NormActConv& layer, const reference::Arenas<T>& arenas,
                            std::int64_t batch, std::int64_t points, const NormChain& chain,
                            std::int64_t block_columns) {
  OANET_CHECK(block_columns > 0, "norm_act_conv_backward: block_columns must be positive");
  const std::int64_t c_in = layer.conv.c_in, c_out = layer.conv.c_out;
  const FeatureShape s{batch, c_in, points};
  const T* weight = arenas.parameters + layer.conv.weight;
  T* d_weight = arenas.gradients + layer.conv.weight;
  add_bias_gradient(arenas.gradients + layer.conv.bias, d_out, batch, c_out, points);
  const std::int64_t width = std::min(block_columns, points);
  Scratch<T> block(c_in * width);  // the chain's output, C_in × width
  T* a = block.data();
  for (std::int64_t b = 0; b < batch; ++b) {
    const T* d_y = d_out + b * c_out * points;
    for (std::int64_t first = 0; first < points; first += width) {
      const std::int64_t cols = std::min(width, points - first);
      norm_chain_apply(a, cols, in, chain, s, b, first, cols);
      gemm(Op::kNone, Op::kTranspose, c_out, c_in, cols, T(1), d_y + first, points, a, cols, T(1),
           d_weight, c_in);
    }
    gemm(Op::kTranspose, Op::kNone, c_in, points, c_out, T(1), weight, c_in, d_y, points, T(0),
         d_in + b * c_in * points, points);
  }
  norm_chain_backward(d_in, arenas.gradients + layer.bn.weight, arenas.gradients + layer.bn.bias,
                      in, chain, arenas.parameters + layer.bn.weight, s);
}

#define OANET_INSTANTIATE(T)                                                                       \
  template void norm_act_conv_forward<T>(T*, const T*, const reference::NormActConv&,              \
                                         const reference::Arenas<T>&, std::int64_t, std::int64_t,  \
                                         bool, NormChain&, const T*, std::int64_t);             \
  template void norm_act_conv_backward<T>(T*, const T*, const T*, const reference::NormActConv&,   \
                                          const reference::Arenas<T>&, std::int64_t, std::int64_t, \
                                          const NormChain&, std::int64_t);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
