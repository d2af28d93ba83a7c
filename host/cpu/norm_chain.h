// The norm chain of a pre-activation unit, [InstanceNorm →] BatchNorm → ReLU, as one affine map
// per row (sample b, channel c) and the ReLU, for the fast CPU network:
//   chain output    a = relu(scale·(x − center) + shift)
//   BatchNorm's     x̂ = xhat_scale·(x − center) + xhat_shift
//   InstanceNorm's  z = in_scale·(x − center)
// The coefficients come from the reference's statistics in double (two passes per row; the
// BatchNorm statistics of an InstanceNorm output from the rows' own, exact in exact arithmetic:
// each row of z has mean 0 and variance var/(var + ε)), and stay double, as does the arithmetic
// per point: each output is rounded once to T, as the reference rounds it. Coefficients rounded
// to float would scale or shift a whole row alike, an error the sums over points that follow do
// not average out (docs/numerics.md): on the default parity fixture that alone made the fast
// network's eval e_hat error 2.6× the double-chain one. No map of the chain is stored: the conv
// reads its output block by block (norm_act_conv.h) and the backward recomputes it from x.
#pragma once
#include <vector>

#include "host/reference/batch_norm.h"
#include "host/reference/feature_map.h"

namespace oanet::cpu {

using reference::FeatureShape;

struct NormChain {
  bool instance_norm = true;
  bool training = false;
  std::vector<double> center, scale, shift, xhat_scale, xhat_shift;  // B×C
  std::vector<double> in_scale;                                      // B×C, with InstanceNorm
  std::vector<double> bn_rstd;                                       // C
};

// The coefficients of |chain| for the unit input |in| (B×C×P); training mode uses the batch
// statistics and updates BatchNorm's running ones as reference::batch_norm_forward does.
template <class T>
void norm_chain_statistics(NormChain& chain, const T* in, const FeatureShape& s, bool instance_norm,
                           const reference::BatchNormTensors<T>& bn, bool training);

// |out| (C×|cols|, row stride |ld_out|) = the chain's output at points [first, first + cols) of
// sample |b|.
template <class T>
void norm_chain_apply(T* out, std::int64_t ld_out, const T* in, const NormChain& chain,
                      const FeatureShape& s, std::int64_t b, std::int64_t first, std::int64_t cols);

// |d| (B×C×P): dL/da on entry, dL/dx on exit. γ's and β's gradients accumulate (+=) into
// |d_gamma| and |d_beta|; |gamma| is BatchNorm's weight.
template <class T>
void norm_chain_backward(T* d, T* d_gamma, T* d_beta, const T* in, const NormChain& chain,
                         const T* gamma, const FeatureShape& s);

}  // namespace oanet::cpu
