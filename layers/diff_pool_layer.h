// DiffPool on the device: embed = unit(x) (B×K×N), S = softmax over the points, out[b] = x[b]·S[b]ᵀ
// (B×C×K). Keeps S (B×K×N) for backward; the embedding lives in the workspace.
#pragma once
#include <string>

#include "layers/norm_act_conv_layer.h"

namespace oanet::layers {

// S = softmax over the points (N) of each row of z (B×K×N), and its backward (shaders
// diff_pool_softmax_forward, diff_pool_softmax_backward_input). z is also overwritten with
// e = exp(z − row max) as a float pair, hi in z and lo in |e_lo| (like z), and |normalizer| (B·K
// float pairs) gets each row's Σ e (of the pairs), for a product that takes e and divides once
// (rt::MatmulOp::pair). |s| null: S is not stored (an eval forward); |e_lo| null: lo is not
// stored (the fast mode's product takes e's float alone).
void record_diff_pool_softmax(const Recorder& rec, const FeatureMap& z, const FeatureMap* s,
                              const rt::BufferRange& normalizer, const FeatureMap* e_lo);
void record_diff_pool_softmax_backward(const Recorder& rec, const FeatureMap& s,
                                       const FeatureMap& ds, const FeatureMap& dz);

class DiffPoolLayer {
 public:
  DiffPoolLayer(rt::Context& context, const ModelArenas& arenas, const std::string& name,
                std::uint32_t batch, std::uint32_t points);

  std::uint32_t clusters() const { return embed_.c_out(); }
  // Record at B×·×|points|, rows |pitch| apart (0: packed), from now on (at most the shape it
  // was built for).
  void set_shape(std::uint32_t batch, std::uint32_t points, std::uint32_t pitch = 0) {
    assignment_.reshape(batch, points, pitch);
  }
  void forward(const Recorder& rec, Workspace& ws, const FeatureMap& x, bool training,
               const FeatureMap& out);
  // dx (B×C×N) stored by |store_dx|.
  void backward(const Recorder& rec, Workspace& ws, const FeatureMap& x, const FeatureMap& d_out,
                const FeatureMap& dx, Store store_dx);

 private:
  NormActConvLayer embed_;
  FeatureBuffer assignment_;  // S, B×K×N
};

}  // namespace oanet::layers
