#include "layers/oafilter_layer.h"

#include "layers/pointwise_ops.h"

namespace oanet::layers {

OaFilterLayer::OaFilterLayer(rt::Context& context, const ModelArenas& arenas,
                             const std::string& name, std::uint32_t batch, rt::Element maps)
    : unit1_(context, arenas, name + ".conv1.1", name + ".conv1.3", Norms::kInstanceAndBatch,
             batch),
      unit2_(context, arenas, name + ".conv2.0", name + ".conv2.2", Norms::kBatch, batch),
      unit3_(context, arenas, name + ".conv3.2", name + ".conv3.4", Norms::kInstanceAndBatch,
             batch) {
  const std::uint32_t c = unit1_.c_in(), k = unit2_.c_in();
  h_ = allocate_feature(context, batch, c, k, maps);
  t_ = allocate_feature(context, batch, k, c, maps);
  v_ = allocate_feature(context, batch, c, k, maps);
}

void OaFilterLayer::set_batch(std::uint32_t batch) {
  for (FeatureBuffer* f : {&h_, &t_, &v_}) f->reshape(batch, f->length);
}

void OaFilterLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
                            const FeatureMap& out) {
  const std::uint32_t b = x.batch, c = x.channels, k = x.length;
  unit1_.forward(rec, ws, x, training, h_.map());
  record_transpose(rec, h_.map(), t_.map(), Store::kOverwrite);
  const FeatureMap t2 = ws.oafilter_t2(b, c, k);
  const FeatureMap t = t_.map();
  unit2_.forward(rec, ws, t, training, t2, &t);  // t2 = t + unit2(t)
  record_transpose(rec, t2, v_.map(), Store::kOverwrite);
  unit3_.forward(rec, ws, v_.map(), training, out, &x);  // out = x + unit3(v)
}

void OaFilterLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                             const FeatureMap& d_out, const FeatureMap& dx) {
  const std::uint32_t b = x.batch, c = x.channels, k = x.length;
  const FeatureMap dv = ws.oafilter_d_v(b, c, k);
  const FeatureMap dt2 = ws.oafilter_d_t2(b, c, k);
  const FeatureMap dt = ws.oafilter_d_t(b, c, k);
  const FeatureMap dh = ws.oafilter_d_h(b, c, k);
  unit3_.backward(rec, ws, v_.map(), d_out, dv, Store::kOverwrite);
  record_transpose(rec, dv, dt2, Store::kOverwrite);
  unit2_.backward(rec, ws, t_.map(), dt2, dt, Store::kOverwrite, &dt2);  // t2 = t + unit2(t)
  record_transpose(rec, dt, dh, Store::kOverwrite);
  unit1_.backward(rec, ws, x, dh, dx, Store::kOverwrite, &d_out);  // out = unit3(v) + x
}

}  // namespace oanet::layers
