// PointCN(C_in → C_out) on the device: out = unit_b(unit_a(x)) + shortcut(x), the shortcut a 1×1
// conv when C_in ≠ C_out, else the identity. Keeps the hidden map (B×C_out×L) for backward.
#pragma once
#include <optional>
#include <string>

#include "layers/norm_act_conv_layer.h"

namespace oanet::layers {

class PointCnLayer {
 public:
  PointCnLayer(rt::Context& context, const ModelArenas& arenas, const std::string& name,
               std::uint32_t batch, std::uint32_t length, rt::Element maps);

  std::uint32_t c_in() const { return first_.c_in(); }
  std::uint32_t c_out() const { return second_.c_out(); }
  // Record at B×·×|length|, rows |pitch| apart (0: packed), from now on (at most the shape it was
  // built for).
  void set_shape(std::uint32_t batch, std::uint32_t length, std::uint32_t pitch = 0) {
    hidden_.reshape(batch, length, pitch);
  }
  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
               const FeatureMap& out);
  // dx overwritten.
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& x, const FeatureMap& d_out,
                const FeatureMap& dx);

 private:
  NormActConvLayer first_, second_;
  std::optional<ConvViews> shortcut_;
  FeatureBuffer hidden_;  // B×C_out×L
};

}  // namespace oanet::layers
