#include "host/reference/batch_norm.h"

#include <cmath>

namespace oanet::reference {
namespace {

template <class T>
using ArrayMap = Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>;
template <class T>
using ConstArrayMap = Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>;

// Channel |c| of sample |b|: P contiguous values.
std::int64_t row_offset(const FeatureShape& s, std::int64_t b, std::int64_t c) {
  return (b * s.channels + c) * s.points;
}

}  // namespace

template <class T>
void batch_norm_forward(T* out, T* xhat, T* rstd, const T* in, const BatchNormTensors<T>& bn,
                        const FeatureShape& s, bool training) {
  const double n = static_cast<double>(s.batch * s.points);
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t c = 0; c < s.channels; ++c) {
    T mean, inv_std;
    if (training) {
      T sum = 0;
      for (std::int64_t b = 0; b < s.batch; ++b)
        sum += ConstArrayMap<T>(in + row_offset(s, b, c), s.points).sum();
      mean = sum / T(n);
      T sq = 0;
      for (std::int64_t b = 0; b < s.batch; ++b)
        sq += (ConstArrayMap<T>(in + row_offset(s, b, c), s.points) - mean).square().sum();
      const T var = sq / T(n);
      inv_std = T(1) / std::sqrt(var + T(kBatchNormEpsilon));
      const T unbiased = n > 1 ? T(sq / T(n - 1)) : var;
      bn.running_mean[c] = T(1 - kBatchNormMomentum) * bn.running_mean[c] +
                           T(kBatchNormMomentum) * mean;
      bn.running_var[c] = T(1 - kBatchNormMomentum) * bn.running_var[c] +
                          T(kBatchNormMomentum) * unbiased;
    } else {
      mean = bn.running_mean[c];
      inv_std = T(1) / std::sqrt(bn.running_var[c] + T(kBatchNormEpsilon));
    }
    rstd[c] = inv_std;
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t o = row_offset(s, b, c);
      ArrayMap<T> xh(xhat + o, s.points);
      xh = (ConstArrayMap<T>(in + o, s.points) - mean) * inv_std;
      ArrayMap<T>(out + o, s.points) = bn.weight[c] * xh + bn.bias[c];
    }
  }
}

template <class T>
void batch_norm_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* xhat,
                         const T* rstd, const T* weight, const FeatureShape& s, bool training) {
  const T n = T(s.batch * s.points);
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t c = 0; c < s.channels; ++c) {
    T sum_g = 0, sum_gx = 0;
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t o = row_offset(s, b, c);
      ConstArrayMap<T> g(d_out + o, s.points);
      sum_g += g.sum();
      sum_gx += (g * ConstArrayMap<T>(xhat + o, s.points)).sum();
    }
    d_weight[c] += sum_gx;
    d_bias[c] += sum_g;
    const T scale = weight[c] * rstd[c];
    const T mean_g = training ? sum_g / n : T(0);
    const T mean_gx = training ? sum_gx / n : T(0);
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t o = row_offset(s, b, c);
      ArrayMap<T>(d_in + o, s.points) =
          scale * (ConstArrayMap<T>(d_out + o, s.points) - mean_g -
                   ConstArrayMap<T>(xhat + o, s.points) * mean_gx);
    }
  }
}

template void batch_norm_forward<float>(float*, float*, float*, const float*,
                                        const BatchNormTensors<float>&, const FeatureShape&, bool);
template void batch_norm_forward<double>(double*, double*, double*, const double*,
                                         const BatchNormTensors<double>&, const FeatureShape&,
                                         bool);
template void batch_norm_backward<float>(float*, float*, float*, const float*, const float*,
                                         const float*, const float*, const FeatureShape&, bool);
template void batch_norm_backward<double>(double*, double*, double*, const double*,
                                          const double*, const double*, const double*,
                                          const FeatureShape&, bool);

}  // namespace oanet::reference
