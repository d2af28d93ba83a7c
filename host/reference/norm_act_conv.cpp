#include "host/reference/norm_act_conv.h"

#include "host/reference/batch_norm.h"
#include "host/reference/conv1x1.h"
#include "host/reference/instance_norm.h"
#include "host/reference/pointwise.h"

namespace oanet::reference {

NormActConv NormActConv::find(const ModelTables& tables, const std::string& bn_name,
                              const std::string& conv_name, bool instance_norm) {
  return NormActConv{instance_norm, BatchNormSlots::find(tables, bn_name),
                     ConvSlots::find(tables, conv_name)};
}

namespace {

template <class T>
BatchNormTensors<T> bn_tensors(const BatchNormSlots& slots, const Arenas<T>& arenas) {
  return BatchNormTensors<T>{arenas.parameters + slots.weight, arenas.parameters + slots.bias,
                             arenas.buffers + slots.running_mean,
                             arenas.buffers + slots.running_var};
}

}  // namespace

template <class T>
void norm_act_conv_forward(T* out, const T* in, const NormActConv& layer, const Arenas<T>& arenas,
                           std::int64_t batch, std::int64_t points, bool training,
                           NormActConvSaved<T>& saved) {
  const FeatureShape s{batch, layer.conv.c_in, points};
  saved.training = training;
  const T* bn_in = in;
  if (layer.instance_norm) {
    saved.normalized.resize(s.size());
    saved.in_rstd.resize(batch * s.channels);
    instance_norm_forward(saved.normalized.data(), saved.in_rstd.data(), in, s);
    bn_in = saved.normalized.data();
  }
  saved.bn_xhat.resize(s.size());
  saved.bn_rstd.resize(s.channels);
  saved.activated.resize(s.size());
  batch_norm_forward(saved.activated.data(), saved.bn_xhat.data(), saved.bn_rstd.data(), bn_in,
                     bn_tensors(layer.bn, arenas), s, training);
  relu_forward(saved.activated.data(), saved.activated.data(), s.size());
  conv1x1_forward(out, saved.activated.data(), arenas.parameters + layer.conv.weight,
                  arenas.parameters + layer.conv.bias,
                  ConvShape{batch, layer.conv.c_in, layer.conv.c_out, points});
}

// Every step works in place in |d_in|: conv → ReLU mask → BatchNorm → InstanceNorm.
template <class T>
void norm_act_conv_backward(T* d_in, const T* d_out, const NormActConv& layer,
                            const Arenas<T>& arenas, std::int64_t batch, std::int64_t points,
                            const NormActConvSaved<T>& saved) {
  const FeatureShape s{batch, layer.conv.c_in, points};
  conv1x1_backward(d_in, arenas.gradients + layer.conv.weight, arenas.gradients + layer.conv.bias,
                   d_out, saved.activated.data(), arenas.parameters + layer.conv.weight,
                   ConvShape{batch, layer.conv.c_in, layer.conv.c_out, points});
  relu_backward(d_in, d_in, saved.activated.data(), s.size());
  batch_norm_backward(d_in, arenas.gradients + layer.bn.weight, arenas.gradients + layer.bn.bias,
                      d_in, saved.bn_xhat.data(), saved.bn_rstd.data(),
                      arenas.parameters + layer.bn.weight, s, saved.training);
  if (layer.instance_norm)
    instance_norm_backward(d_in, d_in, saved.normalized.data(), saved.in_rstd.data(), s);
}

#define OANET_INSTANTIATE(T)                                                                 \
  template void norm_act_conv_forward<T>(T*, const T*, const NormActConv&, const Arenas<T>&, \
                                         std::int64_t, std::int64_t, bool,                   \
                                         NormActConvSaved<T>&);                              \
  template void norm_act_conv_backward<T>(T*, const T*, const NormActConv&, const Arenas<T>&, \
                                          std::int64_t, std::int64_t,                         \
                                          const NormActConvSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
