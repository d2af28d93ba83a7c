#include "layers/pointcn_layer.h"

namespace oanet::layers {

PointCnLayer::PointCnLayer(rt::Context& context, const ModelArenas& arenas, const std::string& name,
                           std::uint32_t batch, std::uint32_t length, rt::Element maps)
    : first_(context, arenas, name + ".conv.1", name + ".conv.3", Norms::kInstanceAndBatch, batch),
      second_(context, arenas, name + ".conv.5", name + ".conv.7", Norms::kInstanceAndBatch,
              batch) {
  if (arenas.tables().parameters.find(name + ".shot_cut.weight")) {
    shortcut_ = arenas.conv(name + ".shot_cut");
  }
  hidden_ = allocate_feature(context, batch, first_.c_out(), length, maps);
}

void PointCnLayer::forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
                           const FeatureMap& out) {
  first_.forward(rec, ws, x, training, hidden_.map());
  second_.forward(rec, ws, hidden_.map(), training, out, shortcut_ ? nullptr : &x);
  if (shortcut_) record_conv_forward(rec, *shortcut_, x, out, Store::kAdd);
}

void PointCnLayer::backward(const Recorder& rec, Workspace& ws, const FeatureMap& x,
                            const FeatureMap& d_out, const FeatureMap& dx) {
  const FeatureMap d_hidden = Workspace::view(ws.d_hidden, x.batch, first_.c_out(), x.length);
  second_.backward(rec, ws, hidden_.map(), d_out, d_hidden, Store::kOverwrite);
  first_.backward(rec, ws, x, d_hidden, dx, Store::kOverwrite, shortcut_ ? nullptr : &d_out);
  if (shortcut_) record_conv_backward(rec, *shortcut_, x, d_out, &dx, Store::kAdd, ws);
}

}  // namespace oanet::layers
