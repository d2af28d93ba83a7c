// The pre-activation unit [InstanceNorm →] BatchNorm → ReLU → 1×1 conv on the device, for one
// (B, L). It keeps only its normalization statistics: backward recomputes the activated map from
// the unit's input (which the caller keeps) into the shared workspace.
#pragma once
#include <string>

#include "layers/conv_ops.h"
#include "layers/model_arenas.h"
#include "layers/norm_ops.h"

namespace oanet::layers {

class NormActConvLayer {
 public:
  NormActConvLayer(rt::Context& context, const ModelArenas& arenas, const std::string& bn_name,
                   const std::string& conv_name, Norms norms, std::uint32_t batch);

  std::uint32_t c_in() const { return conv_.c_in; }
  std::uint32_t c_out() const { return conv_.c_out; }

  // y = conv(relu(bn(in(x)))) (+ |residual|, a B×C_out×L map: the residual block's sum, in the
  // conv's epilogue in fast mode), y B×C_out×L.
  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
               const FeatureMap& y, const FeatureMap* residual = nullptr);
  // Parameter gradients, and dx (stored by |store_dx|) from dy, plus |residual| (the gradient of
  // a residual block's identity path, shaped like dx) where given.
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& x, const FeatureMap& dy,
                const FeatureMap& dx, Store store_dx, const FeatureMap* residual = nullptr);

 private:
  NormChain chain_;
  ConvViews conv_;
  NormStats stats_;
  bool training_ = false;
};

}  // namespace oanet::layers
