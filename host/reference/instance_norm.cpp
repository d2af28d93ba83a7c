#include "host/reference/instance_norm.h"

#include <cmath>

namespace oanet::reference {

template <class T>
void instance_norm_forward(T* out, T* rstd, const T* in, const FeatureShape& s) {
  const std::int64_t rows = s.batch * s.channels;
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t r = 0; r < rows; ++r) {
    Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>> x(in + r * s.points, s.points);  // P
    Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> y(out + r * s.points, s.points);       // P
    // Statistics accumulated in double whatever T is (as PyTorch's CPU kernels do for float).
    const auto xd = x.template cast<double>();
    const double mean = xd.mean();
    const double var = (xd - mean).square().mean();
    const double inv_std = 1.0 / std::sqrt(var + kInstanceNormEpsilon);
    rstd[r] = T(inv_std);
    y = ((xd - mean) * inv_std).template cast<T>();  // rounded once to T
  }
}

template <class T>
void instance_norm_backward(T* d_in, const T* d_out, const T* out, const T* rstd,
                            const FeatureShape& s) {
  const std::int64_t rows = s.batch * s.channels;
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t r = 0; r < rows; ++r) {
    Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>> d_y(d_out + r * s.points, s.points);
    Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>> y(out + r * s.points, s.points);
    const T mean_d = T(d_y.template cast<double>().mean());
    const T mean_dy = T((d_y.template cast<double>() * y.template cast<double>()).mean());
    Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>(d_in + r * s.points, s.points) =
        rstd[r] * (d_y - mean_d - y * mean_dy);
  }
}

template void instance_norm_forward<float>(float*, float*, const float*, const FeatureShape&);
template void instance_norm_forward<double>(double*, double*, const double*, const FeatureShape&);
template void instance_norm_backward<float>(float*, const float*, const float*, const float*,
                                            const FeatureShape&);
template void instance_norm_backward<double>(double*, const double*, const double*,
                                             const double*, const FeatureShape&);

}  // namespace oanet::reference
