#include "host/cpu/pooling_softmax.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <vector>

#include "host/reference/feature_map.h"

namespace oanet::cpu {
namespace {

using reference::kParallelMinValues;
template <class T>
using ArrayMap = Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>;
template <class T>
using ConstArrayMap = Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>;

// Columns [first, last) of this thread's share of |n| columns.
void thread_columns(std::int64_t n, std::int64_t& first, std::int64_t& last) {
  const std::int64_t threads = omp_get_num_threads(), t = omp_get_thread_num();
  first = n * t / threads;
  last = n * (t + 1) / threads;
}

// |e| (double) = |z| converted: Eigen vectorizes its exp on a double array, not on a cast.
template <class T>
void to_double(double* e, const T* z, std::int64_t n) {
#pragma omp simd
  for (std::int64_t i = 0; i < n; ++i) e[i] = double(z[i]);
}

template <class T>
void to_rounded(T* out, const double* e, std::int64_t n) {
#pragma omp simd
  for (std::int64_t i = 0; i < n; ++i) out[i] = T(e[i]);
}

}  // namespace

template <class T>
void softmax_rows(double* s, T* rounded, const T* logits, std::int64_t k, std::int64_t n) {
#pragma omp parallel for schedule(static) if (k * n >= kParallelMinValues)
  for (std::int64_t r = 0; r < k; ++r) {
    ArrayMap<double> e(s + r * n, n);
    to_double(e.data(), logits + r * n, n);
    e = (e - e.maxCoeff()).exp();
    e /= e.sum();
    to_rounded(rounded + r * n, e.data(), n);
  }
}

template <class T>
void softmax_columns(double* s, T* rounded, const T* logits, std::int64_t k, std::int64_t n) {
#pragma omp parallel if (k * n >= kParallelMinValues)
  {
    std::int64_t first, last;
    thread_columns(n, first, last);
    const std::int64_t cols = last - first;
    Eigen::ArrayXd top = Eigen::ArrayXd::Constant(cols, -std::numeric_limits<double>::infinity());
    Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(cols);
    for (std::int64_t r = 0; r < k; ++r)
      for (std::int64_t j = 0; j < cols; ++j)
        top[j] = std::max(top[j], double(logits[r * n + first + j]));
    for (std::int64_t r = 0; r < k; ++r) {
      ArrayMap<double> e(s + r * n + first, cols);
      to_double(e.data(), logits + r * n + first, cols);
      e = (e - top).exp();
      sum += e;
    }
    for (std::int64_t r = 0; r < k; ++r) {
      ArrayMap<double> e(s + r * n + first, cols);
      e /= sum;
      to_rounded(rounded + r * n + first, e.data(), cols);
    }
  }
}

template <class T>
void softmax_rows_backward(T* d, const T* s, std::int64_t k, std::int64_t n) {
#pragma omp parallel for schedule(static) if (k * n >= kParallelMinValues)
  for (std::int64_t r = 0; r < k; ++r) {
    ArrayMap<T> g(d + r * n, n);
    const ConstArrayMap<T> a(s + r * n, n);
    const T dot = T((g.template cast<double>() * a.template cast<double>()).sum());
    g = a * (g - dot);
  }
}

template <class T>
void softmax_columns_backward(T* d, const T* s, std::int64_t k, std::int64_t n) {
#pragma omp parallel if (k * n >= kParallelMinValues)
  {
    std::int64_t first, last;
    thread_columns(n, first, last);
    const std::int64_t cols = last - first;
    Eigen::ArrayXd dot = Eigen::ArrayXd::Zero(cols);
    for (std::int64_t r = 0; r < k; ++r)
      dot += ConstArrayMap<T>(d + r * n + first, cols).template cast<double>() *
             ConstArrayMap<T>(s + r * n + first, cols).template cast<double>();
    const Eigen::Array<T, Eigen::Dynamic, 1> dot_t = dot.template cast<T>();
    for (std::int64_t r = 0; r < k; ++r) {
      ArrayMap<T> g(d + r * n + first, cols);
      g = ConstArrayMap<T>(s + r * n + first, cols) * (g - dot_t);
    }
  }
}

#define OANET_INSTANTIATE(T)                                                           \
  template void softmax_rows<T>(double*, T*, const T*, std::int64_t, std::int64_t);    \
  template void softmax_columns<T>(double*, T*, const T*, std::int64_t, std::int64_t); \
  template void softmax_rows_backward<T>(T*, const T*, std::int64_t, std::int64_t);    \
  template void softmax_columns_backward<T>(T*, const T*, std::int64_t, std::int64_t);
OANET_INSTANTIATE(float)
OANET_INSTANTIATE(double)
#undef OANET_INSTANTIATE

}  // namespace oanet::cpu
