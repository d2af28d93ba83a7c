#include "host/reference/conv1x1.h"

#include "host/reference/feature_map.h"

namespace oanet::reference {

// Eigen's GEMM is multithreaded (OpenMP); the loop over the batch stays sequential so the
// products do not nest parallel regions.
template <class T>
void conv1x1_forward(T* out, const T* in, const T* weight, const T* bias, const ConvShape& s) {
  const FeatureShape in_shape{s.batch, s.c_in, s.points}, out_shape{s.batch, s.c_out, s.points};
  ConstMapRM<T> w(weight, s.c_out, s.c_in);                         // C_out×C_in
  Eigen::Map<const VectorX<T>> b_vec(bias, s.c_out);                // C_out
  for (std::int64_t b = 0; b < s.batch; ++b) {
    // Accumulated in double and rounded once to T: in float, the sums over C_in (up to the
    // K = 500 channels of an OAFilter's cluster mixing) otherwise add rounding that the later
    // stages amplify through the epipolar residual (see diff_pool.cpp). A no-op cast for double.
    MatrixRM<double> y = w.template cast<double>() *
                         sample_matrix(in, in_shape, b).template cast<double>();  // C_out×P
    y.colwise() += b_vec.template cast<double>();
    sample_matrix(out, out_shape, b) = y.template cast<T>();
  }
}

template <class T>
void conv1x1_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* in,
                      const T* weight, const ConvShape& s) {
  const FeatureShape in_shape{s.batch, s.c_in, s.points}, out_shape{s.batch, s.c_out, s.points};
  ConstMapRM<T> w(weight, s.c_out, s.c_in);                         // C_out×C_in
  MapRM<T> d_w(d_weight, s.c_out, s.c_in);                          // C_out×C_in
  Eigen::Map<VectorX<T>> d_b(d_bias, s.c_out);                      // C_out
  for (std::int64_t b = 0; b < s.batch; ++b) {
    ConstMapRM<T> d_y = sample_matrix(d_out, out_shape, b);         // C_out×P
    d_w.noalias() += d_y * sample_matrix(in, in_shape, b).transpose();
    d_b += d_y.rowwise().sum();
    if (d_in) sample_matrix(d_in, in_shape, b).noalias() = w.transpose() * d_y;
  }
}

template void conv1x1_forward<float>(float*, const float*, const float*, const float*,
                                     const ConvShape&);
template void conv1x1_forward<double>(double*, const double*, const double*, const double*,
                                      const ConvShape&);
template void conv1x1_backward<float>(float*, float*, float*, const float*, const float*,
                                      const float*, const ConvShape&);
template void conv1x1_backward<double>(double*, double*, double*, const double*, const double*,
                                       const double*, const ConvShape&);

}  // namespace oanet::reference
