// The fast CPU network's pre-activation unit, [InstanceNorm →] BatchNorm → ReLU → 1×1 conv
// (reference::NormActConv describes its tensors), with the chain fused into the conv: the chain's
// output is formed block by block of |block_columns| points (norm_chain_apply, into a buffer that
// stays in cache) and multiplied there by sgemm (dgemm in double), so the unit's input is read
// once and the chain's maps are never stored. The backward recomputes each block the same way
// for the weight gradient dW = Σ dY·aᵀ, and d_a = Wᵀ·dY goes through the chain's backward.
// Gradient contract: parameter gradients accumulate into arenas.gradients; d_in overwrites.
#pragma once
#include "host/cpu/norm_chain.h"
#include "host/reference/norm_act_conv.h"

namespace oanet::cpu {

// Points per block: the chain's output block (C_in × 256 values, 128 KiB in float at C_in 128)
// stays in L2 while the product reads it. `oanet bench model`, docs/PERFORMANCE.md 2026-12-24.
inline constexpr std::int64_t kChainBlockColumns = 2048;

// |out| (B×C_out×P) = W · chain(|in|) + bias, plus |residual| (B×C_out×P; may be |out| itself)
// when not null. Training mode updates BatchNorm's running statistics.
template <class T>
void norm_act_conv_forward(T* out, const T* in, const reference::NormActConv& layer,
                           const reference::Arenas<T>& arenas, std::int64_t batch,
                           std::int64_t points, bool training, NormChain& chain,
                           const T* residual = nullptr,
                           std::int64_t block_columns = kChainBlockColumns);

// |d_in| (B×C_in×P, overwritten) from |d_out| (B×C_out×P); |in| is the forward's input.
template <class T>
void norm_act_conv_backward(T* d_in, const T* d_out, const T* in,
                            const reference::NormActConv& layer, const reference::Arenas<T>& arenas,
                            std::int64_t batch, std::int64_t points, const NormChain& chain,
                            std::int64_t block_columns = kChainBlockColumns);

}  // namespace oanet::cpu
