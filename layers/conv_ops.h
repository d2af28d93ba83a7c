// A 1×1 convolution on the runtime's batched matmul (runtime/matmul.h):
//   forward:  Y[b] = W · X[b] + bias (+ Y[b] when accumulating: a residual added in place):
//             exact mode compensated (matmul_compensated_bias) and rounded once, fast mode plain
//             (matmul_bias, or matmul_bias_affine_relu with the norm chain fused into the load)
//   backward: dW = Σ_b dY[b] · X[b]ᵀ (one batched A·Bᵀ into scratch, then a deterministic sum over
//             b; in fast mode with the norm chain fused into X's load), d_bias = Σ_{b,l} dY
//             (conv_backward_bias), dX = Wᵀ · dY (Aᵀ·B).
#pragma once
#include "layers/feature_map.h"
#include "layers/model_arenas.h"
#include "layers/recorder.h"
#include "layers/workspace.h"

namespace oanet::layers {

void record_conv_forward(const Recorder& rec, const ConvViews& conv, const FeatureMap& x,
                         const FeatureMap& y, Store store);
// Fast mode: y = W·relu(a ⊙ x + s) + b (+ |residual|, a map shaped like y, added in the same
// epilogue), the norm chain's affine (2×B×C_in, NormStats::affine) applied as x is loaded.
void record_conv_forward_affine_relu(const Recorder& rec, const ConvViews& conv,
                                     const FeatureMap& x, const rt::BufferRange& affine,
                                     const FeatureMap& y, const FeatureMap* residual);
// Weight and bias gradients (overwritten); dX (stored by |store_dx|) when |dx| is non-null.
// |x_affine| (fast mode, optional): the conv's input is relu(a ⊙ x + s), the norm chain's affine
// applied as x is loaded by the dW product (matmul_affine_relu), so it is never stored.
void record_conv_backward(const Recorder& rec, const ConvViews& conv, const FeatureMap& x,
                          const FeatureMap& dy, const FeatureMap* dx, Store store_dx,
                          Workspace& workspace, const rt::BufferRange* x_affine = nullptr);

}  // namespace oanet::layers
