#include "host/cpu/diff_pool.h"

#include "host/cpu/blas.h"
#include "host/cpu/norm_act_conv.h"
#include "host/cpu/pooling_product.h"
#include "host/cpu/pooling_softmax.h"
#include "host/cpu/scratch.h"

namespace oanet::cpu {

template <class T>
void diff_pool_forward(T* out, const T* in, const reference::DiffPool& layer,
                       const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                       bool training, DiffPoolSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters(), n = points;
  saved.assignment.resize(batch * k * n);
  norm_act_conv_forward(saved.assignment.data(), in, layer.embed, arenas, batch, n, training,
                        saved.embed);
  Scratch<double> s(k * n);  // S in double
  for (std::int64_t b = 0; b < batch; ++b) {
    T* a = saved.assignment.data() + b * k * n;  // K×N: the logits, then S
    softmax_rows(s.data(), a, a, k, n);
    product_with_assignment(out + b * c * k, in + b * c * n, s.data(), Op::kTranspose, c, k, n);
  }
}

template <class T>
void diff_pool_backward(T* d_in, const T* d_out, const T* in, const reference::DiffPool& layer,
                        const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                        const DiffPoolSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters(), n = points;
  Scratch<T> d_embed(batch * k * n);  // B×K×N
  for (std::int64_t b = 0; b < batch; ++b) {
    // dS = d_yᵀ · X, then through the softmax.
    gemm(Op::kTranspose, Op::kNone, k, n, c, T(1), d_out + b * c * k, k, in + b * c * n, n, T(0),
         d_embed.data() + b * k * n, n);
    softmax_rows_backward(d_embed.data() + b * k * n, saved.assignment.data() + b * k * n, k, n);
  }
  norm_act_conv_backward(d_in, d_embed.data(), in, layer.embed, arenas, batch, n, saved.embed);
  for (std::int64_t b = 0; b < batch; ++b)  // the product's X factor: d_in += d_y · S
    gemm(Op::kNone, Op::kNone, c, n, k, T(1), d_out + b * c * k, k,
         saved.assignment.data() + b * k * n, n, T(1), d_in + b * c * n, n);
}

#define OANET_INSTANTIATE(T)                                                                   \
  template void diff_pool_forward<T>(T*, const T*, const reference::DiffPool&,                 \
                                     const reference::Arenas<T>&, std::int64_t, std::int64_t,  \
                                     bool, DiffPoolSaved<T>&);                                 \
  template void diff_pool_backward<T>(T*, const T*, const T*, const reference::DiffPool&,      \
                                      const reference::Arenas<T>&, std::int64_t, std::int64_t, \
                                      const DiffPoolSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
