// The per-correspondence weights of the eight-point step, w = relu(tanh(logit)) (§1.8, §2 of
// oanet-implementation.md): not normalized, no epsilon, in [0, 1).
#pragma once
#include <cmath>
#include <cstdint>

namespace oanet {

// |logits|: n → |w|: n.
template <class T>
void relu_tanh(const T* logits, std::int64_t n, T* w) {
  for (std::int64_t i = 0; i < n; ++i) w[i] = logits[i] > T(0) ? std::tanh(logits[i]) : T(0);
}

// dL/dlogit = dL/dw · [logit > 0] · (1 − tanh²(logit)). |logits|, |d_w|: n; overwrites |d_logits|.
// At logit = 0 the subgradient 0 is used, as PyTorch's relu backward does.
template <class T>
void relu_tanh_backward(const T* logits, const T* d_w, std::int64_t n, T* d_logits) {
  for (std::int64_t i = 0; i < n; ++i) {
    const T t = std::tanh(logits[i]);
    d_logits[i] = logits[i] > T(0) ? d_w[i] * (T(1) - t * t) : T(0);
  }
}

}  // namespace oanet
