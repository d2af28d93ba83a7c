#include "layers/oafilter_layer.h"

#include "layers/pointwise_ops.h"

namespace oanet::layers {

OaFilterLayer::OaFilterLayer(rt::Context& context, const ModelArenas& arenas,
                             const std::string& name, std::uint32_t batch)
    : unit1_(context, arenas, name + ".conv1.1", name + ".conv1.3", true, batch),
      unit2_(context, arenas, name + ".conv2.0", name + ".conv2.2", false, batch),
      unit3_(context, arenas, name + ".conv3.2", name + ".conv3.4", true, batch) {
  const std::uint32_t c = unit1_.c_in(), k = unit2_.c_in();
  h_ = allocate_feature(context, batch, c, k);
  t_ = allocate_feature(context, batch, k, c);
  v_ = allocate_feature(context, batch, c, k);
}

void OaFilterLayer::set_batch(std::uint32_t batch) {
  for (FeatureBuffer* f : {&h_, &t_, &v_}) f->reshape(batch, f->length);
}

void OaFilterLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                            bool training, const FeatureMap& out) {
  const std::uint32_t b = x.batch, c = x.channels, k = x.length;
  unit1_.forward(rec, ws, x, training, h_.map());
  record_transpose(rec, h_.map(), t_.map(), false);
  const FeatureMap t2 = Workspace::view(ws.cluster[0], b, k, c);
  unit2_.forward(rec, ws, t_.map(), training, t2);
  record_channel_copy(rec, t_.map(), 0, t2, 0, k, true);
  record_transpose(rec, t2, v_.map(), false);
  unit3_.forward(rec, ws, v_.map(), training, out);
  record_channel_copy(rec, x, 0, out, 0, c, true);
}

void OaFilterLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                             const FeatureMap& d_out, const FeatureMap& dx) {
  const std::uint32_t b = x.batch, c = x.channels, k = x.length;
  const FeatureMap dv = Workspace::view(ws.cluster[0], b, c, k);
  const FeatureMap dt2 = Workspace::view(ws.cluster[1], b, k, c);
  const FeatureMap dt = Workspace::view(ws.cluster[2], b, k, c);
  const FeatureMap dh = Workspace::view(ws.cluster[3], b, c, k);
  unit3_.backward(rec, ws, v_.map(), d_out, dv, false);
  record_transpose(rec, dv, dt2, false);
  unit2_.backward(rec, ws, t_.map(), dt2, dt, false);
  record_channel_copy(rec, dt2, 0, dt, 0, k, true);  // the residual t2 = t + unit2(t)
  record_transpose(rec, dt, dh, false);
  unit1_.backward(rec, ws, x, dh, dx, false);
  record_channel_copy(rec, d_out, 0, dx, 0, c, true);  // out = unit3(v) + x
}

}  // namespace oanet::layers
