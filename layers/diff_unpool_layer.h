// Order-aware DiffUnpool on the device: embed = unit(x_up) (B×K×N, from the pre-pool point
// features), S = softmax over the clusters, out[b] = x_down[b]·S[b] (B×C×N), written into a
// channel range of a wider map (the l1_2 concatenation) so no copy is needed. Keeps S.
#pragma once
#include <string>

#include "layers/norm_act_conv_layer.h"

namespace oanet::layers {

// S = softmax over the clusters (K) of each column of z (B×K×N), and its backward (shaders
// diff_unpool_softmax_forward, diff_unpool_softmax_backward_input). z becomes the hi and |e_lo|
// the lo of exp(z − column max), |normalizer| (B·N float pairs) each column's Σ e. |s| null: S is
// not stored (an eval forward).
void record_diff_unpool_softmax(const Recorder& rec, const FeatureMap& z, const FeatureMap* s,
                                const rt::BufferRange& normalizer, const FeatureMap& e_lo);
void record_diff_unpool_softmax_backward(const Recorder& rec, const FeatureMap& s,
                                         const FeatureMap& ds, const FeatureMap& dz);

class DiffUnpoolLayer {
 public:
  DiffUnpoolLayer(rt::Context& context, const ModelArenas& arenas, const std::string& name,
                  std::uint32_t batch, std::uint32_t points);

  std::uint32_t clusters() const { return embed_.c_out(); }
  // Record at B×·×|points|, rows |pitch| apart (0: packed), from now on (at most the shape it
  // was built for).
  void set_shape(std::uint32_t batch, std::uint32_t points, std::uint32_t pitch = 0) {
    assignment_.reshape(batch, points, pitch);
  }
  // Writes channels [out_offset, out_offset + C) of |out| (B×C_total×N).
  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& x_up, const FeatureMap& x_down,
               bool training, const FeatureMap& out, std::uint32_t out_offset);
  // From channels [offset, offset + C) of |d_out|: d_up added into, d_down overwritten.
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& x_up,
                const FeatureMap& x_down, const FeatureMap& d_out, std::uint32_t offset,
                const FeatureMap& d_up, const FeatureMap& d_down);

 private:
  NormActConvLayer embed_;
  FeatureBuffer assignment_;  // S, B×K×N
};

}  // namespace oanet::layers
