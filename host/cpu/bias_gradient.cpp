#include "host/cpu/bias_gradient.h"

#include "host/reference/feature_map.h"

namespace oanet::cpu {

template <class T>
void add_bias_gradient(T* d_bias, const T* d_out, std::int64_t batch, std::int64_t channels,
                       std::int64_t points) {
#pragma omp parallel for schedule(static) if (batch * channels * points >= \
                                              reference::kParallelMinValues)
  for (std::int64_t c = 0; c < channels; ++c) {
    double sum = 0;
    for (std::int64_t b = 0; b < batch; ++b) {
      const T* row = d_out + (b * channels + c) * points;
#pragma omp simd reduction(+ : sum)
      for (std::int64_t p = 0; p < points; ++p) sum += double(row[p]);
    }
    d_bias[c] += T(sum);
  }
}

template void add_bias_gradient<float>(float*, const float*, std::int64_t, std::int64_t,
                                       std::int64_t);
template void add_bias_gradient<double>(double*, const double*, std::int64_t, std::int64_t,
                                        std::int64_t);

}  // namespace oanet::cpu
