#include "host/cpu/conv1x1.h"

#include "host/cpu/bias_gradient.h"
#include "host/cpu/blas.h"

namespace oanet::cpu {

template <class T>
void conv1x1_forward(T* out, const T* in, const T* weight, const T* bias,
                     const reference::ConvShape& s) {
  for (std::int64_t b = 0; b < s.batch; ++b) {
    T* y = out + b * s.c_out * s.points;
    for (std::int64_t o = 0; o < s.c_out; ++o)
      for (std::int64_t p = 0; p < s.points; ++p) y[o * s.points + p] = bias[o];
    gemm(Op::kNone, Op::kNone, s.c_out, s.points, s.c_in, T(1), weight, s.c_in,
         in + b * s.c_in * s.points, s.points, T(1), y, s.points);
  }
}

template <class T>
void conv1x1_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* in, const T* weight,
                      const reference::ConvShape& s, bool add_to_d_in) {
  add_bias_gradient(d_bias, d_out, s.batch, s.c_out, s.points);
  for (std::int64_t b = 0; b < s.batch; ++b) {
    const T* d_y = d_out + b * s.c_out * s.points;
    gemm(Op::kNone, Op::kTranspose, s.c_out, s.c_in, s.points, T(1), d_y, s.points,
         in + b * s.c_in * s.points, s.points, T(1), d_weight, s.c_in);
    if (d_in)
      gemm(Op::kTranspose, Op::kNone, s.c_in, s.points, s.c_out, T(1), weight, s.c_in, d_y,
           s.points, add_to_d_in ? T(1) : T(0), d_in + b * s.c_in * s.points, s.points);
  }
}

template void conv1x1_forward<float>(float*, const float*, const float*, const float*,
                                     const reference::ConvShape&);
template void conv1x1_forward<double>(double*, const double*, const double*, const double*,
                                      const reference::ConvShape&);
template void conv1x1_backward<float>(float*, float*, float*, const float*, const float*,
                                      const float*, const reference::ConvShape&, bool);
template void conv1x1_backward<double>(double*, double*, double*, const double*, const double*,
                                       const double*, const reference::ConvShape&, bool);

}  // namespace oanet::cpu
