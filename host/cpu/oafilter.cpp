#include "host/cpu/oafilter.h"

#include "host/cpu/norm_act_conv.h"
#include "host/cpu/scratch.h"
#include "host/reference/pointwise.h"

namespace oanet::cpu {

using reference::FeatureShape;
using reference::transpose_samples;

template <class T>
void oafilter_forward(T* out, const T* in, const reference::OAFilter& layer,
                      const reference::Arenas<T>& arenas, std::int64_t batch, bool training,
                      OAFilterSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters();
  const std::int64_t size = batch * c * k;
  Scratch<T> h(size);  // B×C×K, then B×K×C
  saved.mixing_in.resize(size);
  saved.unit3_in.resize(size);
  norm_act_conv_forward(h.data(), in, layer.unit1, arenas, batch, k, training, saved.unit1);
  transpose_samples(saved.mixing_in.data(), h.data(), FeatureShape{batch, c, k});
  norm_act_conv_forward(h.data(), saved.mixing_in.data(), layer.unit2, arenas, batch, c, training,
                        saved.unit2, saved.mixing_in.data());
  transpose_samples(saved.unit3_in.data(), h.data(), FeatureShape{batch, k, c});
  norm_act_conv_forward(out, saved.unit3_in.data(), layer.unit3, arenas, batch, k, training,
                        saved.unit3, in);
}

template <class T>
void oafilter_backward(T* d_in, const T* d_out, const T* in, const reference::OAFilter& layer,
                       const reference::Arenas<T>& arenas, std::int64_t batch,
                       const OAFilterSaved<T>& saved) {
  const std::int64_t c = layer.channels(), k = layer.clusters();
  const std::int64_t size = batch * c * k;
  Scratch<T> d_h(size), d_t(size), d_mixed(size);  // B×C×K, B×K×C, B×K×C
  norm_act_conv_backward(d_h.data(), d_out, saved.unit3_in.data(), layer.unit3, arenas, batch, k,
                         saved.unit3);
  transpose_samples(d_t.data(), d_h.data(), FeatureShape{batch, c, k});
  norm_act_conv_backward(d_mixed.data(), d_t.data(), saved.mixing_in.data(), layer.unit2, arenas,
                         batch, c, saved.unit2);
  reference::add_inplace(d_t.data(), d_mixed.data(), size);
  transpose_samples(d_h.data(), d_t.data(), FeatureShape{batch, k, c});
  norm_act_conv_backward(d_in, d_h.data(), in, layer.unit1, arenas, batch, k, saved.unit1);
  reference::add_inplace(d_in, d_out, size);
}

#define OANET_INSTANTIATE(T)                                                             \
  template void oafilter_forward<T>(T*, const T*, const reference::OAFilter&,            \
                                    const reference::Arenas<T>&, std::int64_t, bool,     \
                                    OAFilterSaved<T>&);                                  \
  template void oafilter_backward<T>(T*, const T*, const T*, const reference::OAFilter&, \
                                     const reference::Arenas<T>&, std::int64_t,          \
                                     const OAFilterSaved<T>&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
