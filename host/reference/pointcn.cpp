#include "host/reference/pointcn.h"

#include "host/reference/conv1x1.h"
#include "host/reference/pointwise.h"

namespace oanet::reference {

PointCN PointCN::find(const ModelTables& tables, const std::string& name) {
  PointCN layer;
  layer.first = NormActConv::find(tables, name + ".conv.1", name + ".conv.3", true);
  layer.second = NormActConv::find(tables, name + ".conv.5", name + ".conv.7", true);
  layer.has_shortcut = tables.parameters.find(name + ".shot_cut.weight") != nullptr;
  if (layer.has_shortcut) layer.shortcut = ConvSlots::find(tables, name + ".shot_cut");
  return layer;
}

template <class T>
void pointcn_forward(T* out, const T* in, const PointCN& layer, const Arenas<T>& arenas,
                     std::int64_t batch, std::int64_t points, bool training,
                     PointCNSaved<T>& saved) {
  const std::int64_t out_size = batch * layer.c_out() * points;
  saved.hidden.resize(out_size);
  norm_act_conv_forward(saved.hidden.data(), in, layer.first, arenas, batch, points, training,
                        saved.first);
  norm_act_conv_forward(out, saved.hidden.data(), layer.second, arenas, batch, points, training,
                        saved.second);
  if (!layer.has_shortcut) {
    add_inplace(out, in, out_size);
    return;
  }
  std::vector<T> skip(out_size);  // B×C_out×N
  conv1x1_forward(skip.data(), in, arenas.parameters + layer.shortcut.weight,
                  arenas.parameters + layer.shortcut.bias,
                  ConvShape{batch, layer.c_in(), layer.c_out(), points});
  add_inplace(out, skip.data(), out_size);
}

template <class T>
void pointcn_backward(T* d_in, const T* d_out, const T* in, const PointCN& layer,
                      const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                      const PointCNSaved<T>& saved) {
  const std::int64_t in_size = batch * layer.c_in() * points;
  std::vector<T> d_hidden(batch * layer.c_out() * points);  // B×C_out×N
  norm_act_conv_backward(d_hidden.data(), d_out, layer.second, arenas, batch, points,
                         saved.second);
  norm_act_conv_backward(d_in, d_hidden.data(), layer.first, arenas, batch, points, saved.first);
  if (!layer.has_shortcut) {
    add_inplace(d_in, d_out, in_size);
    return;
  }
  std::vector<T> d_skip(in_size);  // B×C_in×N
  conv1x1_backward(d_skip.data(), arenas.gradients + layer.shortcut.weight,
                   arenas.gradients + layer.shortcut.bias, d_out, in,
                   arenas.parameters + layer.shortcut.weight,
                   ConvShape{batch, layer.c_in(), layer.c_out(), points});
  add_inplace(d_in, d_skip.data(), in_size);
}

#define OANET_INSTANTIATE(T)                                                               \
  template void pointcn_forward<T>(T*, const T*, const PointCN&, const Arenas<T>&,         \
                                   std::int64_t, std::int64_t, bool, PointCNSaved<T>&);    \
  template void pointcn_backward<T>(T*, const T*, const T*, const PointCN&, const Arenas<T>&, \
                                    std::int64_t, std::int64_t, const PointCNSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
