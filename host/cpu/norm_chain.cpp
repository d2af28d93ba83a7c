#include "host/cpu/norm_chain.h"

#include <cmath>
#include <vector>

#include "host/reference/instance_norm.h"

namespace oanet::cpu {
namespace {

using reference::kBatchNormEpsilon;
using reference::kBatchNormMomentum;
using reference::kInstanceNormEpsilon;
using reference::kParallelMinValues;

// Σ x over |n| values, in double (the vectorized order: deterministic for a build).
template <class T>
double sum_of(const T* x, std::int64_t n) {
  double sum = 0;
#pragma omp simd reduction(+ : sum)
  for (std::int64_t i = 0; i < n; ++i) sum += double(x[i]);
  return sum;
}

// Σ (x − mean)² over |n| values, in double.
template <class T>
double centered_squares(const T* x, std::int64_t n, double mean) {
  double sq = 0;
#pragma omp simd reduction(+ : sq)
  for (std::int64_t i = 0; i < n; ++i) {
    const double d = double(x[i]) - mean;
    sq += d * d;
  }
  return sq;
}

}  // namespace

template <class T>
void norm_chain_statistics(NormChain& chain, const T* in, const FeatureShape& s, bool instance_norm,
                           const reference::BatchNormTensors<T>& bn, bool training) {
  const std::int64_t rows = s.batch * s.channels, p = s.points;
  chain.instance_norm = instance_norm;
  chain.training = training;
  for (std::vector<double>* v : {&chain.center, &chain.scale, &chain.shift, &chain.xhat_scale,
                                 &chain.xhat_shift, &chain.in_scale})
    v->resize(rows);
  chain.bn_rstd.resize(s.channels);
  std::vector<double> row_mean, row_var;  // InstanceNorm's, per row
  if (instance_norm) {
    row_mean.resize(rows);
    row_var.resize(rows);
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
    for (std::int64_t r = 0; r < rows; ++r) {
      row_mean[r] = sum_of(in + r * p, p) / double(p);
      row_var[r] = centered_squares(in + r * p, p, row_mean[r]) / double(p);
    }
  }
  const double n = double(s.batch * p);
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t c = 0; c < s.channels; ++c) {
    double bn_mean = bn.running_mean[c], bn_var = bn.running_var[c];
    if (training) {
      if (instance_norm) {  // of z: mean 0, each row's variance var/(var + ε)
        double sum = 0;
        for (std::int64_t b = 0; b < s.batch; ++b) {
          const std::int64_t r = b * s.channels + c;
          sum += row_var[r] / (row_var[r] + kInstanceNormEpsilon);
        }
        bn_mean = 0;
        bn_var = sum / double(s.batch);
      } else {
        double sum = 0, sq = 0;
        for (std::int64_t b = 0; b < s.batch; ++b) sum += sum_of(in + (b * s.channels + c) * p, p);
        bn_mean = sum / n;
        for (std::int64_t b = 0; b < s.batch; ++b)
          sq += centered_squares(in + (b * s.channels + c) * p, p, bn_mean);
        bn_var = sq / n;
      }
      const double unbiased = n > 1 ? bn_var * n / (n - 1) : bn_var;
      bn.running_mean[c] =
          T((1 - kBatchNormMomentum) * bn.running_mean[c] + kBatchNormMomentum * bn_mean);
      bn.running_var[c] =
          T((1 - kBatchNormMomentum) * bn.running_var[c] + kBatchNormMomentum * unbiased);
    }
    const double bn_rstd = 1.0 / std::sqrt(bn_var + kBatchNormEpsilon);
    chain.bn_rstd[c] = bn_rstd;
    const double gamma = bn.weight[c], beta = bn.bias[c];
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t r = b * s.channels + c;
      // x̂ = p·(x − μ) + q, with μ the row's mean (InstanceNorm) or the channel's.
      double mu = bn_mean, in_rstd = 1, xp = bn_rstd, xq = 0;
      if (instance_norm) {
        mu = row_mean[r];
        in_rstd = 1.0 / std::sqrt(row_var[r] + kInstanceNormEpsilon);
        xp = bn_rstd * in_rstd;
        xq = -bn_rstd * bn_mean;
      }
      chain.center[r] = mu;
      chain.xhat_scale[r] = xp;
      chain.xhat_shift[r] = xq;
      chain.scale[r] = gamma * xp;
      chain.shift[r] = gamma * xq + beta;
      chain.in_scale[r] = in_rstd;
    }
  }
}

template <class T>
void norm_chain_apply(T* out, std::int64_t ld_out, const T* in, const NormChain& chain,
                      const FeatureShape& s, std::int64_t b, std::int64_t first,
                      std::int64_t cols) {
#pragma omp parallel for schedule(static) if (s.channels * cols >= kParallelMinValues)
  for (std::int64_t c = 0; c < s.channels; ++c) {
    const std::int64_t r = b * s.channels + c;
    const T* x = in + r * s.points + first;
    T* y = out + c * ld_out;
    const double center = chain.center[r], scale = chain.scale[r], shift = chain.shift[r];
#pragma omp simd
    for (std::int64_t j = 0; j < cols; ++j) {
      const double v = scale * (double(x[j]) - center) + shift;
      y[j] = T(v < 0 ? 0 : v);  // a NaN stays NaN, as std::max(v, 0) keeps it
    }
  }
}

// Per row, the backward is affine in the masked gradient g and in x − center: with BatchNorm's
// sums over its channel and InstanceNorm's over the row (each Σ of g, g·(x − c), x − c and
// (x − c)² over the row, in double), d_x = A·g + B·(x − center) + C. So the map is read twice:
// once for the mask and the sums, once for d_x.
template <class T>
void norm_chain_backward(T* d, T* d_gamma, T* d_beta, const T* in, const NormChain& chain,
                         const T* gamma, const FeatureShape& s) {
  const std::int64_t p = s.points;
  const double n = double(s.batch * p);
#pragma omp parallel for schedule(static) if (s.size() >= kParallelMinValues)
  for (std::int64_t c = 0; c < s.channels; ++c) {
    // The row sums of sample b at [4b]: Σ g, Σ g·(x − c), Σ (x − c), Σ (x − c)².
    std::vector<double> sums(4 * s.batch);
    double sum_g = 0, sum_gx = 0;  // BatchNorm's, over the channel: Σ g, Σ g·x̂
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t r = b * s.channels + c;
      const T* x = in + r * p;
      T* g = d + r * p;
      const double center = chain.center[r], scale = chain.scale[r], shift = chain.shift[r];
      double sg = 0, sgd = 0, s1 = 0, s2 = 0;
#pragma omp simd reduction(+ : sg, sgd, s1, s2)
      for (std::int64_t i = 0; i < p; ++i) {
        const double dx = double(x[i]) - center;
        const double v = scale * dx + shift;  // as the forward computed it: the same ReLU mask
        const T gv = g[i];                    // loaded unconditionally, so the loop vectorizes
        const T gi = v > 0 ? gv : T(0);
        g[i] = gi;
        sg += double(gi);
        sgd += double(gi) * dx;
        s1 += dx;
        s2 += dx * dx;
      }
      sums[4 * b] = sg;
      sums[4 * b + 1] = sgd;
      sums[4 * b + 2] = s1;
      sums[4 * b + 3] = s2;
      sum_g += sg;
      sum_gx += chain.xhat_scale[r] * sgd + chain.xhat_shift[r] * sg;
    }
    d_gamma[c] += T(sum_gx);
    d_beta[c] += T(sum_g);
    // BatchNorm: d_z = k·(g − mean_g − x̂·mean_gx) = alpha·g + beta·(x − c) + gamma0 per row.
    const double k = double(gamma[c]) * chain.bn_rstd[c];
    const double mean_g = chain.training ? sum_g / n : 0, mean_gx = chain.training ? sum_gx / n : 0;
    for (std::int64_t b = 0; b < s.batch; ++b) {
      const std::int64_t r = b * s.channels + c;
      const double xs = chain.xhat_scale[r], xo = chain.xhat_shift[r];
      const double alpha = k, beta = -k * mean_gx * xs, gamma0 = -k * (mean_g + mean_gx * xo);
      double a = alpha, bx = beta, c0 = gamma0;
      if (chain.instance_norm) {
        // InstanceNorm: d_x = zs·(d_z − mean(d_z) − z·mean(d_z·z)), z = zs·(x − c).
        const double sg = sums[4 * b], sgd = sums[4 * b + 1], s1 = sums[4 * b + 2],
                     s2 = sums[4 * b + 3];
        const double zs = chain.in_scale[r], rows = double(p);
        const double mean_d = (alpha * sg + beta * s1 + gamma0 * rows) / rows;
        const double mean_dz = zs * (alpha * sgd + beta * s2 + gamma0 * s1) / rows;
        a = zs * alpha;
        bx = zs * (beta - mean_dz * zs);
        c0 = zs * (gamma0 - mean_d);
      }
      const T* x = in + r * p;
      T* g = d + r * p;
      const double center = chain.center[r];
#pragma omp simd
      for (std::int64_t i = 0; i < p; ++i)
        g[i] = T(a * double(g[i]) + bx * (double(x[i]) - center) + c0);
    }
  }
}

#define OANET_INSTANTIATE(T)                                                              \
  template void norm_chain_statistics<T>(NormChain&, const T*, const FeatureShape&, bool, \
                                         const reference::BatchNormTensors<T>&, bool);    \
  template void norm_chain_apply<T>(T*, std::int64_t, const T*, const NormChain&,         \
                                    const FeatureShape&, std::int64_t, std::int64_t,      \
                                    std::int64_t);                                        \
  template void norm_chain_backward<T>(T*, T*, T*, const T*, const NormChain&, const T*,  \
                                       const FeatureShape&);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
