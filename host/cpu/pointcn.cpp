#include "host/cpu/pointcn.h"

#include "host/cpu/conv1x1.h"
#include "host/cpu/norm_act_conv.h"
#include "host/cpu/scratch.h"
#include "host/reference/pointwise.h"

namespace oanet::cpu {

template <class T>
void pointcn_forward(T* out, const T* in, const reference::PointCN& layer,
                     const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                     bool training, PointCNSaved<T>& saved) {
  saved.hidden.resize(batch * layer.c_out() * points);
  norm_act_conv_forward(saved.hidden.data(), in, layer.first, arenas, batch, points, training,
                        saved.first);
  const T* residual = in;
  if (layer.has_shortcut) {
    cpu::conv1x1_forward(out, in, arenas.parameters + layer.shortcut.weight,
                         arenas.parameters + layer.shortcut.bias,
                         reference::ConvShape{batch, layer.c_in(), layer.c_out(), points});
    residual = out;
  }
  norm_act_conv_forward(out, saved.hidden.data(), layer.second, arenas, batch, points, training,
                        saved.second, residual);
}

template <class T>
void pointcn_backward(T* d_in, const T* d_out, const T* in, const reference::PointCN& layer,
                      const reference::Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                      const PointCNSaved<T>& saved) {
  Scratch<T> d_hidden(batch * layer.c_out() * points);  // B×C_out×N
  norm_act_conv_backward(d_hidden.data(), d_out, saved.hidden.data(), layer.second, arenas, batch,
                         points, saved.second);
  norm_act_conv_backward(d_in, d_hidden.data(), in, layer.first, arenas, batch, points,
                         saved.first);
  if (!layer.has_shortcut) {
    reference::add_inplace(d_in, d_out, batch * layer.c_in() * points);
    return;
  }
  cpu::conv1x1_backward(d_in, arenas.gradients + layer.shortcut.weight,
                        arenas.gradients + layer.shortcut.bias, d_out, in,
                        arenas.parameters + layer.shortcut.weight,
                        reference::ConvShape{batch, layer.c_in(), layer.c_out(), points}, true);
}

#define OANET_INSTANTIATE(T)                                                                      \
  template void pointcn_forward<T>(T*, const T*, const reference::PointCN&,                       \
                                   const reference::Arenas<T>&, std::int64_t, std::int64_t, bool, \
                                   PointCNSaved<T>&);                                             \
  template void pointcn_backward<T>(T*, const T*, const T*, const reference::PointCN&,            \
                                    const reference::Arenas<T>&, std::int64_t, std::int64_t,      \
                                    const PointCNSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
