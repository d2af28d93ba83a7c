// The fast CPU network: OANet's stages on this folder's layers (every conv and pooling product
// on an optimized BLAS, the norm chains fused into the convs), inside the reference's model
// (reference::OanetModel: stage inputs, the eight-point step, losses and their backward are the
// reference's own code). FastModel<float> is `--device cpu`'s default (`--precision fast`);
// FastModel<double> exists so that the tests can hold its arithmetic to the double reference.
// Numerics and the rule it is held to: docs/numerics.md, "The fast CPU network".
#pragma once
#include "host/cpu/oan_block.h"
#include "host/reference/oanet_model.h"

namespace oanet::cpu {

struct FastNetwork {
  template <class T>
  using Saved = OanBlockSaved<T>;
  static constexpr const char* kName = "cpu fast";
  template <class T>
  static void forward(const T* in, const reference::OanBlock& block,
                      const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                      bool training, Saved<T>& saved) {
    oan_block_forward(in, block, arenas, batch, points, training, saved);
  }
  template <class T>
  static void backward(T* d_in, const T* d_logits, const T* in, const reference::OanBlock& block,
                       const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                       const Saved<T>& saved) {
    oan_block_backward(d_in, d_logits, in, block, arenas, batch, points, saved);
  }
};

template <class T>
using FastModel = reference::OanetModel<T, FastNetwork>;

}  // namespace oanet::cpu

namespace oanet::reference {
extern template class OanetModel<float, cpu::FastNetwork>;
extern template class OanetModel<double, cpu::FastNetwork>;
}  // namespace oanet::reference
