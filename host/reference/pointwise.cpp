#include "host/reference/pointwise.h"

#include <algorithm>

namespace oanet::reference {

template <class T>
void relu_forward(T* out, const T* in, std::int64_t n) {
#pragma omp parallel for schedule(static) if (n >= kParallelMinValues)
  for (std::int64_t i = 0; i < n; ++i) out[i] = std::max(in[i], T(0));
}

template <class T>
void relu_backward(T* d_in, const T* d_out, const T* out, std::int64_t n) {
#pragma omp parallel for schedule(static) if (n >= kParallelMinValues)
  for (std::int64_t i = 0; i < n; ++i) d_in[i] = out[i] > T(0) ? d_out[i] : T(0);
}

template <class T>
void add_inplace(T* y, const T* x, std::int64_t n) {
#pragma omp parallel for schedule(static) if (n >= kParallelMinValues)
  for (std::int64_t i = 0; i < n; ++i) y[i] += x[i];
}

template <class T>
void concat_channels(T* out, const T* a, std::int64_t c_a, const T* b, std::int64_t c_b,
                     std::int64_t batch, std::int64_t points) {
  const std::int64_t size_a = c_a * points, size_b = c_b * points;
  for (std::int64_t s = 0; s < batch; ++s) {
    std::copy_n(a + s * size_a, size_a, out + s * (size_a + size_b));
    std::copy_n(b + s * size_b, size_b, out + s * (size_a + size_b) + size_a);
  }
}

template <class T>
void split_channels(T* d_a, std::int64_t c_a, T* d_b, std::int64_t c_b, const T* d_out,
                    std::int64_t batch, std::int64_t points) {
  const std::int64_t size_a = c_a * points, size_b = c_b * points;
  for (std::int64_t s = 0; s < batch; ++s) {
    const T* sample = d_out + s * (size_a + size_b);
    if (d_a) std::copy_n(sample, size_a, d_a + s * size_a);
    if (d_b) std::copy_n(sample + size_a, size_b, d_b + s * size_b);
  }
}

template <class T>
void transpose_samples(T* out, const T* in, const FeatureShape& s) {
  const FeatureShape t{s.batch, s.points, s.channels};
  for (std::int64_t b = 0; b < s.batch; ++b)
    sample_matrix(out, t, b) = sample_matrix(in, s, b).transpose();
}

#define OANET_INSTANTIATE(T)                                                                \
  template void relu_forward<T>(T*, const T*, std::int64_t);                               \
  template void relu_backward<T>(T*, const T*, const T*, std::int64_t);                    \
  template void add_inplace<T>(T*, const T*, std::int64_t);                                \
  template void concat_channels<T>(T*, const T*, std::int64_t, const T*, std::int64_t,     \
                                   std::int64_t, std::int64_t);                            \
  template void split_channels<T>(T*, std::int64_t, T*, std::int64_t, const T*,            \
                                  std::int64_t, std::int64_t);                             \
  template void transpose_samples<T>(T*, const T*, const FeatureShape&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::reference
