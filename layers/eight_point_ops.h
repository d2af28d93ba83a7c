// Recording of the device side of the weighted eight-point step and of the losses on the logits:
// w = relu(tanh(z)), XwX per sample (downloaded for the host eigensolver), its backward
// dL/dz from the host's dL/dXwX, the episym residual under the host's E, the classification loss
// sums and gradient.
#pragma once
#include "layers/feature_map.h"
#include "layers/recorder.h"

namespace oanet::layers {

// Per sample: the 81 entries of XwX as float pairs (81 hi, then 81 lo) + the non-zero weight count.
inline constexpr std::uint32_t kGramValues = 163;

// w = relu(tanh z) elementwise over |count| values (B×N, or B×pitch with the padding).
void record_weights(const Recorder& rec, rt::BufferRange logits, std::uint64_t count,
                    rt::BufferRange weights);
// |gram|: B×kGramValues floats, |xs|: B×N×4, |weights|: B×N, samples |pitch| apart.
void record_gram(const Recorder& rec, rt::BufferRange xs, rt::BufferRange weights,
                 std::uint32_t batch, std::uint32_t points, std::uint32_t pitch,
                 rt::BufferRange gram);
// dz = (X_i G X_iᵀ) · d relu(tanh(z))/dz with G = dL/dXwX = sym(u eᵀ) given as |d_gram| B×18
// floats (u, e) per sample (overwrites dz).
void record_gram_backward(const Recorder& rec, rt::BufferRange xs, rt::BufferRange logits,
                          rt::BufferRange d_gram, std::uint32_t batch, std::uint32_t points,
                          rt::BufferRange dz);
// residual (B×N, samples |pitch| apart) = episym(xs, e) with ε = 1e-15, |e| B×9.
void record_episym(const Recorder& rec, rt::BufferRange xs, rt::BufferRange e, std::uint32_t batch,
                   std::uint32_t points, std::uint32_t pitch, rt::BufferRange residual);

// stats (B×8): per-sample sums of the balanced classification loss (classification_loss_forward).
void record_classification_loss(const Recorder& rec, rt::BufferRange logits, rt::BufferRange ys,
                                std::uint32_t batch, std::uint32_t points, float geod_th,
                                rt::BufferRange stats);
// dz += d(weight · L_cls)/dz.
void record_classification_loss_backward(const Recorder& rec, rt::BufferRange logits,
                                         rt::BufferRange ys, rt::BufferRange stats,
                                         std::uint32_t batch, std::uint32_t points,
                                         float geod_th, float weight, rt::BufferRange dz);

}  // namespace oanet::layers
