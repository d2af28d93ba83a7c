// DiffPool on the device: embed = unit(x) (B×K×N), S = softmax over the points, out[b] = x[b]·S[b]ᵀ
// (B×C×K). Keeps S (B×K×N) for backward; the embedding lives in the workspace.
#pragma once
#include <string>

#include "layers/norm_act_conv_layer.h"

namespace oanet::layers {

class DiffPoolLayer {
 public:
  DiffPoolLayer(rt::Context& context, const ModelArenas& arenas, const std::string& name,
                std::uint32_t batch, std::uint32_t points);

  std::uint32_t clusters() const { return embed_.c_out(); }
  // Record at B×·×|points| from now on (at most the shape it was built for).
  void set_shape(std::uint32_t batch, std::uint32_t points) { assignment_.reshape(batch, points); }
  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
               const FeatureMap& out);
  // dx (B×C×N) overwritten, or added when |accumulate_dx|.
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& x, const FeatureMap& d_out,
                const FeatureMap& dx, bool accumulate_dx);

 private:
  NormActConvLayer embed_;
  FeatureBuffer assignment_;  // S, B×K×N
};

}  // namespace oanet::layers
