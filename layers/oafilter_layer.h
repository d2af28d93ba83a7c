// OAFilter(C, K) on the device, on cluster features x (B×C×K):
//   h = unit1(x) (B×C×K);  t = hᵀ (B×K×C);  t2 = t + unit2(t) (BN over the cluster axis, K×K conv);
//   v = t2ᵀ (B×C×K);       out = unit3(v) + x.
// Keeps h, t and v (three B×C×K maps, small: K ≪ N); t2 and every gradient live in the workspace.
#pragma once
#include <string>

#include "layers/norm_act_conv_layer.h"

namespace oanet::layers {

class OaFilterLayer {
 public:
  OaFilterLayer(rt::Context& context, const ModelArenas& arenas, const std::string& name,
                std::uint32_t batch, rt::Element maps);

  // Record at batch |batch| from now on (at most the batch it was built for).
  void set_batch(std::uint32_t batch);

  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
               const FeatureMap& out);
  // dx overwritten.
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& x, const FeatureMap& d_out,
                const FeatureMap& dx);

 private:
  NormActConvLayer unit1_, unit2_, unit3_;
  FeatureBuffer h_, t_, v_;  // B×C×K, B×K×C, B×C×K
};

}  // namespace oanet::layers
