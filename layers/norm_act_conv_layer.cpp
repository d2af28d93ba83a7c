#include "layers/norm_act_conv_layer.h"

#include "layers/pointwise_ops.h"

namespace oanet::layers {

NormActConvLayer::NormActConvLayer(rt::Context& context, const ModelArenas& arenas,
                                   const std::string& bn_name, const std::string& conv_name,
                                   Norms norms, std::uint32_t batch)
    : chain_{norms, arenas.batch_norm(bn_name)}, conv_(arenas.conv(conv_name)) {
  stats_ = allocate_norm_stats(context, batch, conv_.c_in, norms);
}

void NormActConvLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                               bool training, const FeatureMap& y, const FeatureMap* residual) {
  training_ = training;
  if (rec.fast()) {  // the chain as the convolution's operand load: its output is never stored
    record_norm_affine(rec, chain_, x, stats_, training);
    record_conv_forward_affine_relu(rec, conv_, x, rt::whole(stats_.affine), y, residual);
    return;
  }
  const FeatureMap act =
      Workspace::view(ws.activated, x.batch, x.channels, x.length, rt::Element::kFloat32, x.pitch);
  record_norm_relu_forward(rec, chain_, x, stats_, training, act);
  record_conv_forward(rec, conv_, act, y, Store::kOverwrite);
  if (residual) record_channel_copy(rec, *residual, 0, y, 0, y.channels, Store::kAdd);
}

void NormActConvLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                                const FeatureMap& dy, const FeatureMap& dx, Store store_dx,
                                const FeatureMap* residual) {
  const FeatureMap d_act = Workspace::view(ws.d_activated, x.batch, x.channels, x.length);
  if (rec.fast()) {  // the chain as the dW product's operand load, as in the forward
    const rt::BufferRange affine = rt::whole(stats_.affine);
    record_conv_backward(rec, conv_, x, dy, &d_act, Store::kOverwrite, ws, &affine);
  } else {
    const FeatureMap act = Workspace::view(ws.activated, x.batch, x.channels, x.length);
    record_norm_relu_apply(rec, chain_, x, stats_, training_, act);
    record_conv_backward(rec, conv_, act, dy, &d_act, Store::kOverwrite, ws);
  }
  record_norm_relu_backward(rec, chain_, x, stats_, d_act, dx, store_dx, residual);
}

}  // namespace oanet::layers
