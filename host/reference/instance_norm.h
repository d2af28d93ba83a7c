// InstanceNorm ("context normalization"): per sample and channel over the P points,
//   out = (in − μ) · rstd,  rstd = 1/√(σ² + 1e-3),  σ² the biased variance; no affine.
// Same in training and eval. Saved for backward: |out| and |rstd|.
// Gradient contract: d_in overwrites; it may alias d_out (in place).
// Derivation: docs/derivations/instance_norm.md.
#pragma once
#include "host/reference/feature_map.h"

namespace oanet::reference {

inline constexpr double kInstanceNormEpsilon = 1e-3;

// |out|, |in|: B×C×P; |rstd|: B×C.
template <class T>
void instance_norm_forward(T* out, T* rstd, const T* in, const FeatureShape& s);

// d_in = rstd · (d_out − mean(d_out) − out · mean(d_out ⊙ out)), means over the points.
template <class T>
void instance_norm_backward(T* d_in, const T* d_out, const T* out, const T* rstd,
                            const FeatureShape& s);

}  // namespace oanet::reference
