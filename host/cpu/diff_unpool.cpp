#include "host/cpu/diff_unpool.h"

#include "host/cpu/blas.h"
#include "host/cpu/norm_act_conv.h"
#include "host/cpu/pooling_product.h"
#include "host/cpu/pooling_softmax.h"
#include "host/cpu/scratch.h"

namespace oanet::cpu {

template <class T>
void diff_unpool_forward(T* out, const T* in_up, const T* in_down,
                         const reference::DiffUnpool& layer, const reference::Arenas<T>& arenas,
                         std::int64_t batch, std::int64_t points, bool training,
                         DiffUnpoolSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters(), n = points;
  saved.assignment.resize(batch * k * n);
  norm_act_conv_forward(saved.assignment.data(), in_up, layer.embed, arenas, batch, n, training,
                        saved.embed);
  Scratch<double> s(k * n);  // S in double
  for (std::int64_t b = 0; b < batch; ++b) {
    T* a = saved.assignment.data() + b * k * n;  // K×N: the logits, then S
    softmax_columns(s.data(), a, a, k, n);
    product_with_assignment(out + b * c * n, in_down + b * c * k, s.data(), Op::kNone, c, n, k);
  }
}

template <class T>
void diff_unpool_backward(T* d_up, T* d_down, const T* d_out, const T* in_up, const T* in_down,
                          const reference::DiffUnpool& layer, const reference::Arenas<T>& arenas,
                          std::int64_t batch, std::int64_t points,
                          const DiffUnpoolSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters(), n = points;
  Scratch<T> d_embed(batch * k * n);  // B×K×N
  for (std::int64_t b = 0; b < batch; ++b) {
    const T* d_y = d_out + b * c * n;                  // C×N
    const T* a = saved.assignment.data() + b * k * n;  // K×N
    gemm(Op::kNone, Op::kTranspose, c, k, n, T(1), d_y, n, a, n, T(0), d_down + b * c * k, k);
    // dS = X_downᵀ · d_y, then through the softmax.
    gemm(Op::kTranspose, Op::kNone, k, n, c, T(1), in_down + b * c * k, k, d_y, n, T(0),
         d_embed.data() + b * k * n, n);
    softmax_columns_backward(d_embed.data() + b * k * n, a, k, n);
  }
  norm_act_conv_backward(d_up, d_embed.data(), in_up, layer.embed, arenas, batch, n, saved.embed);
}

#define OANET_INSTANTIATE(T)                                                                       \
  template void diff_unpool_forward<T>(T*, const T*, const T*, const reference::DiffUnpool&,       \
                                       const reference::Arenas<T>&, std::int64_t, std::int64_t,    \
                                       bool, DiffUnpoolSaved<T>&);                                 \
  template void diff_unpool_backward<T>(T*, T*, const T*, const T*, const T*,                      \
                                        const reference::DiffUnpool&, const reference::Arenas<T>&, \
                                        std::int64_t, std::int64_t, const DiffUnpoolSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
