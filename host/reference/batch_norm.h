// BatchNorm with affine parameters, per channel over the batch and the points (B×P values):
//   training: xhat = (in − μ_B) / √(σ²_B + 1e-5) with the biased batch variance, and the running
//             statistics updated with momentum 0.1 from μ_B and the *unbiased* variance
//             σ²_B · n/(n − 1), n = B·P (PyTorch's rule);
//   eval:     xhat = (in − running_mean) / √(running_var + 1e-5), running statistics unchanged;
//   out = γ · xhat + β.
// Saved for backward: |xhat| (B×C×P) and |rstd| (C).
// Gradient contract: d_weight, d_bias accumulate; d_in overwrites and may alias d_out.
// Derivation: docs/derivations/batch_norm.md.
#pragma once
#include "host/reference/feature_map.h"

namespace oanet::reference {

inline constexpr double kBatchNormEpsilon = 1e-5;
inline constexpr double kBatchNormMomentum = 0.1;

template <class T>
struct BatchNormTensors {
  const T* weight = nullptr;     // γ, C
  const T* bias = nullptr;       // β, C
  T* running_mean = nullptr;     // C, updated in training
  T* running_var = nullptr;      // C, updated in training
};

// |out|, |xhat|, |in|: B×C×P; |rstd|: C. |out| may alias |in|.
template <class T>
void batch_norm_forward(T* out, T* xhat, T* rstd, const T* in, const BatchNormTensors<T>& bn,
                        const FeatureShape& s, bool training);

// training: d_in = γ·rstd·(g − mean(g) − xhat·mean(g ⊙ xhat)), g = d_out, means over B×P;
// eval:     d_in = γ·rstd·d_out.
template <class T>
void batch_norm_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* xhat,
                         const T* rstd, const T* weight, const FeatureShape& s, bool training);

}  // namespace oanet::reference
