// Recording of the pre-activation chain [InstanceNorm →] BatchNorm → ReLU (shaders
// channel_stats_forward, norm_relu_forward, norm_relu_backward_params, norm_relu_backward_input;
// in the fast precision mode instance_norm_moments_forward and norm_affine_forward, whose affine
// map the convolutions apply as they load their operand, forward and backward).
// Only the statistics are kept for backward (B×G + G values per chain): the normalized and
// activated maps are recomputed from the chain's input, which the previous layer keeps anyway.
#pragma once
#include "layers/feature_map.h"
#include "layers/recorder.h"

namespace oanet::layers {

// The forward kernels take each ε as a float pair, the backward kernels rounded to float.
inline constexpr double kInstanceNormEpsilon = 1e-3;
inline constexpr double kBatchNormEpsilon = 1e-5;
inline constexpr float kBatchNormMomentum = 0.1f;

// One BatchNorm's tensors: views of the parameter, gradient and running-statistics arenas.
struct BatchNormViews {
  rt::BufferRange gamma, beta;                // G, parameters
  rt::BufferRange d_gamma, d_beta;            // G, gradients (overwritten by backward)
  rt::BufferRange running_mean, running_var;  // G, buffers
};

// Statistics of one chain for one (B, L), owned by the layer: float pairs, the hi parts first
// (what the backward kernels read), then the lo parts (channel_stats_forward.comp).
// Which norms a chain applies before its ReLU.
enum class Norms { kInstanceAndBatch, kBatch };

struct NormStats {
  rt::Buffer in_mean, in_var;  // 2×B×G (InstanceNorm), when the chain has one
  rt::Buffer bn_mean, bn_var;  // 2×G (batch statistics, training mode)
  // Fast mode: the chain as y = relu(a·x + s) per (b, g), 2×B×G (a, then s): what the next
  // convolution applies to its operand (rt::MatmulOp::prologue).
  rt::Buffer affine;
};

NormStats allocate_norm_stats(rt::Context& context, std::uint32_t batch, std::uint32_t channels,
                              Norms norms);

struct NormChain {
  Norms norms = Norms::kInstanceAndBatch;
  bool instance_norm() const { return norms == Norms::kInstanceAndBatch; }
  BatchNormViews bn;
};

// Exact mode: statistics (training: batch statistics + running update; eval: running statistics
// are used), then y = relu(bn(in(x))). |y| has the shape of |x|.
void record_norm_relu_forward(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                              NormStats& stats, bool training, const FeatureMap& y);
// Fast mode: the statistics (plain float: instance_norm_moments_forward over the B·G rows where
// the chain has an InstanceNorm and B > 1, then norm_affine_forward over the G channels) and
// |stats|.affine, without applying them. In an eval forward the rows' kernel writes the affine
// map itself (its BatchNorm takes the running statistics), one dispatch instead of two.
void record_norm_affine(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                        NormStats& stats, bool training);
// Exact mode, only the elementwise apply (the statistics of an earlier forward are reused):
// backward's recomputation of the activated map.
void record_norm_relu_apply(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                            const NormStats& stats, bool training, const FeatureMap& y);
// Training-mode backward: dγ, dβ (overwritten) and dx (stored by |store|) from dy, the gradient
// of y; plus |residual| (a map shaped like dx) where given: a residual block's identity-path
// gradient, summed by the same kernel.
void record_norm_relu_backward(const Recorder& rec, const NormChain& chain, const FeatureMap& x,
                               const NormStats& stats, const FeatureMap& dy, const FeatureMap& dx,
                               Store store, const FeatureMap* residual = nullptr);

}  // namespace oanet::layers
