#include "host/cpu/pooling_product.h"

#include <type_traits>

#include "host/cpu/scratch.h"
#include "host/reference/feature_map.h"

namespace oanet::cpu {

template <class T>
void product_with_assignment(T* c, const T* a, const double* s, Op op_s, std::int64_t m,
                             std::int64_t n, std::int64_t k) {
  const std::int64_t ld_s = op_s == Op::kNone ? n : k;
  if constexpr (std::is_same_v<T, double>) {
    gemm(Op::kNone, op_s, m, n, k, 1.0, a, k, s, ld_s, 0.0, c, n);
  } else {
    Scratch<double> a_double(m * k), c_double(m * n);
    double *a_d = a_double.data(), *c_d = c_double.data();
#pragma omp parallel for schedule(static) if (m * k >= reference::kParallelMinValues)
    for (std::int64_t i = 0; i < m * k; ++i) a_d[i] = double(a[i]);
    gemm(Op::kNone, op_s, m, n, k, 1.0, a_d, k, s, ld_s, 0.0, c_d, n);
#pragma omp parallel for schedule(static) if (m * n >= reference::kParallelMinValues)
    for (std::int64_t i = 0; i < m * n; ++i) c[i] = T(c_d[i]);
  }
}

template void product_with_assignment<float>(float*, const float*, const double*, Op, std::int64_t,
                                             std::int64_t, std::int64_t);
template void product_with_assignment<double>(double*, const double*, const double*, Op,
                                              std::int64_t, std::int64_t, std::int64_t);

}  // namespace oanet::cpu
