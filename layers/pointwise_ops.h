// Recording of the parameter-free kernels between layers: the two softmaxes of the pooling layers,
// the OAFilter transpose, channel concatenation (slice copy/add), the stage input, the bias
// gradient and the batch sum of the convolutions.
#pragma once
#include "layers/feature_map.h"
#include "layers/recorder.h"

namespace oanet::layers {

// s = softmax over the positions (L) of each row of z (B×K×L): DiffPool. And its backward.
// z is also overwritten with e = exp(z − row max) as a float pair, hi in z and lo in |e_lo| (like
// z), and |normalizer| (B·K float pairs) gets each row's Σ e, for a product that takes e in twice
// float's precision and divides once (rt::MatmulOp::b_low, column_divisor).
void record_softmax_rows(const Recorder& rec, const FeatureMap& z, const FeatureMap& s,
                         const rt::BufferRange& normalizer, const FeatureMap& e_lo);
void record_softmax_rows_backward(const Recorder& rec, const FeatureMap& s, const FeatureMap& ds,
                                  const FeatureMap& dz);
// s = softmax over the channels (K) of each column of z (B×K×N): DiffUnpool. And its backward.
// z becomes the hi and |e_lo| the lo of exp(z − column max), |normalizer| (B·N float pairs) each
// column's Σ e.
void record_softmax_columns(const Recorder& rec, const FeatureMap& z, const FeatureMap& s,
                            const rt::BufferRange& normalizer, const FeatureMap& e_lo);
void record_softmax_columns_backward(const Recorder& rec, const FeatureMap& s,
                                     const FeatureMap& ds, const FeatureMap& dz);

// y[b] = x[b]ᵀ (B×C×L → B×L×C), overwritten or added (|accumulate|).
void record_transpose(const Recorder& rec, const FeatureMap& x, const FeatureMap& y,
                      bool accumulate);

// dst channels [dst_offset, +channels) (+)= src channels [src_offset, +channels).
void record_channel_copy(const Recorder& rec, const FeatureMap& src, std::uint32_t src_offset,
                         const FeatureMap& dst, std::uint32_t dst_offset, std::uint32_t channels,
                         bool accumulate);

// The stage input B×(4+s[+2])×N from xs (B×N×4), sides (B×N×s, may be empty when s = 0) and,
// for later stages, the previous stage's residual and weights (B×N each; |has_prev|).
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
