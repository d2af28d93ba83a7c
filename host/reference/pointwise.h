// The parameter-free pieces between layers: ReLU, residual add, channel concatenation (and its
// backward, the split), and the per-sample transpose B×C×P ↔ B×P×C used by the OAFilter.
// Gradient contract: every backward here overwrites its outputs.
#pragma once
#include <cstdint>

#include "host/reference/feature_map.h"

namespace oanet::reference {

// out = max(in, 0), |n| values; |out| may alias |in|.
template <class T>
void relu_forward(T* out, const T* in, std::int64_t n);
// d_in = d_out where out > 0, else 0 (|out| the forward output); |d_in| may alias |d_out|.
template <class T>
void relu_backward(T* d_in, const T* d_out, const T* out, std::int64_t n);

// y += x, |n| values: the residual add (its backward passes d_out to both branches).
template <class T>
void add_inplace(T* y, const T* x, std::int64_t n);

// out (B×(C_a+C_b)×P) = [a (B×C_a×P), b (B×C_b×P)] along the channels, a first.
template <class T>
void concat_channels(T* out, const T* a, std::int64_t c_a, const T* b, std::int64_t c_b,
                     std::int64_t batch, std::int64_t points);
// The backward of concat: d_a, d_b (either may be null) from d_out.
template <class T>
void split_channels(T* d_a, std::int64_t c_a, T* d_b, std::int64_t c_b, const T* d_out,
                    std::int64_t batch, std::int64_t points);

// out[b] = in[b]ᵀ: |in| B×C×P (shape |s|) → |out| B×P×C. Its own backward, with |s| swapped.
template <class T>
void transpose_samples(T* out, const T* in, const FeatureShape& s);

}  // namespace oanet::reference
