// Recording of the parameter-free kernels between layers: the OAFilter transpose, channel
// concatenation (slice copy/add), the stage input, the bias gradient and the batch sum of the
// convolutions.
#pragma once
#include "layers/feature_map.h"
#include "layers/recorder.h"

namespace oanet::layers {

// y[b] = x[b]ᵀ (B×C×L → B×L×C), stored by |store|.
void record_transpose(const Recorder& rec, const FeatureMap& x, const FeatureMap& y, Store store);

// dst channels [dst_offset, +channels) = (or +=, by |store|) src channels [src_offset, +channels).
void record_channel_copy(const Recorder& rec, const FeatureMap& src, std::uint32_t src_offset,
                         const FeatureMap& dst, std::uint32_t dst_offset, std::uint32_t channels,
                         Store store);

// The stage input B×(4+s[+2])×N from xs (B×N×4), sides (B×N×s, may be empty when s = 0) and,
// for later stages, the previous stage's residual and weights (B×N each, samples |out|'s row
// pitch apart; |has_prev|); |out|'s padding gets 0.
void record_stage_input(const Recorder& rec, rt::BufferRange xs, rt::BufferRange sides,
                        std::uint32_t side_channels, rt::BufferRange residual,
                        rt::BufferRange weights, bool has_prev, const FeatureMap& out);

// d_bias[c] = Σ_{b,l} d_out[b, c, l] (overwritten).
void record_conv_bias_gradient(const Recorder& rec, const FeatureMap& d_out,
                               rt::BufferRange d_bias);

// y[j] = Σ_b x[b·size + j] (overwritten).
void record_batch_sum(const Recorder& rec, rt::BufferRange x, std::uint32_t batch,
                      std::uint32_t size, rt::BufferRange y);

}  // namespace oanet::layers
