#include "host/reference/oafilter.h"

#include "host/reference/pointwise.h"

namespace oanet::reference {

OAFilter OAFilter::find(const ModelTables& tables, const std::string& name) {
  return OAFilter{NormActConv::find(tables, name + ".conv1.1", name + ".conv1.3", true),
                  NormActConv::find(tables, name + ".conv2.0", name + ".conv2.2", false),
                  NormActConv::find(tables, name + ".conv3.2", name + ".conv3.4", true)};
}

template <class T>
void oafilter_forward(T* out, const T* in, const OAFilter& layer, const Arenas<T>& arenas,
                      std::int64_t batch, bool training, OAFilterSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters();
  const std::int64_t size = batch * c * k;
  std::vector<T> h(size), t(size), mixed(size);  // B×C×K, B×K×C, B×K×C
  norm_act_conv_forward(h.data(), in, layer.unit1, arenas, batch, k, training, saved.unit1);
  transpose_samples(t.data(), h.data(), FeatureShape{batch, c, k});
  norm_act_conv_forward(mixed.data(), t.data(), layer.unit2, arenas, batch, c, training,
                        saved.unit2);
  add_inplace(t.data(), mixed.data(), size);
  transpose_samples(h.data(), t.data(), FeatureShape{batch, k, c});
  norm_act_conv_forward(out, h.data(), layer.unit3, arenas, batch, k, training, saved.unit3);
  add_inplace(out, in, size);
}

template <class T>
void oafilter_backward(T* d_in, const T* d_out, const OAFilter& layer, const Arenas<T>& arenas,
                       std::int64_t batch, const OAFilterSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters();
  const std::int64_t size = batch * c * k;
  std::vector<T> d_h(size), d_t(size), d_mixed(size);  // B×C×K, B×K×C, B×K×C
  norm_act_conv_backward(d_h.data(), d_out, layer.unit3, arenas, batch, k, saved.unit3);
  transpose_samples(d_t.data(), d_h.data(), FeatureShape{batch, c, k});
  norm_act_conv_backward(d_mixed.data(), d_t.data(), layer.unit2, arenas, batch, c, saved.unit2);
  add_inplace(d_t.data(), d_mixed.data(), size);
  transpose_samples(d_h.data(), d_t.data(), FeatureShape{batch, k, c});
  norm_act_conv_backward(d_in, d_h.data(), layer.unit1, arenas, batch, k, saved.unit1);
  add_inplace(d_in, d_out, size);
}

#define OANET_INSTANTIATE(T)                                                                 \
  template void oafilter_forward<T>(T*, const T*, const OAFilter&, const Arenas<T>&,         \
                                    std::int64_t, bool, OAFilterSaved<T>&);                  \
  template void oafilter_backward<T>(T*, const T*, const OAFilter&, const Arenas<T>&,        \
                                     std::int64_t, const OAFilterSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
