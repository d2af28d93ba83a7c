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
    // Statistics accumulated in double whatever T is (as PyTorch's CPU kernels do for float).
    double mean, inv_std;
    if (training) {
      double sum = 0;
      for (std::int64_t b = 0; b < s.batch; ++b)
        sum += ConstArrayMap<T>(in + row_offset(s, b, c), s.points).template cast<double>().sum();
      const double mean_d = sum / n;
      double sq = 0;
      for (std::int64_t b = 0; b < s.batch; ++b)
        sq += (ConstArrayMap<T>(in + row_offset(s, b, c), s.points).template cast<double>() -
               mean_d)
                  .square()
                  .sum();
      const double var = sq / n;
      mean = mean_d;
      inv_std = 1.0 / std::sqrt(var + kBatchNormEpsilon);
      const double unbiased = n > 1 ? sq / (n - 1) : var;
      bn.running_mean[c] = T((1 - kBatchNormMomentum) * bn.running_mean[c] +
                             kBatchNormMomentum * mean_d);
      bn.running_var[c] = T((1 - kBatchNormMomentum) * bn.running_var[c] +
                            kBatchNormMomentum * unbiased);
    } else {
      mean = bn.running_mean[c];
      inv_std = 1.0 / std::sqrt(double(bn.running_var[c]) + kBatchNormEpsilon);
    }
    rstd[c] = T(inv_std);
    // Each output rounded once to T.
    const double gamma = bn.weight[c], beta = bn.bias[c];
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t o = row_offset(s, b, c);
      const auto xh = (ConstArrayMap<T>(in + o, s.points).template cast<double>() - mean) * inv_std;
      ArrayMap<T>(xhat + o, s.points) = xh.template cast<T>();
      ArrayMap<T>(out + o, s.points) = (gamma * xh + beta).template cast<T>();
    }
  }
}

template <class T>
void batch_norm_backward(T* d_in, T* d_weight, T* d_bias, const T* d_out, const T* xhat,
                         const T* rstd, const T* weight, const FeatureShape& s, bool training) {
  const double n = static_cast<double>(s.batch * s.points);
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t c = 0; c < s.channels; ++c) {
    double sum_g = 0, sum_gx = 0;
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t o = row_offset(s, b, c);
      const auto g = ConstArrayMap<T>(d_out + o, s.points).template cast<double>();
      sum_g += g.sum();
      sum_gx += (g * ConstArrayMap<T>(xhat + o, s.points).template cast<double>()).sum();
    }
    d_weight[c] += T(sum_gx);
    d_bias[c] += T(sum_g);
    const T scale = weight[c] * rstd[c];
    const T mean_g = training ? T(sum_g / n) : T(0);
    const T mean_gx = training ? T(sum_gx / n) : T(0);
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
