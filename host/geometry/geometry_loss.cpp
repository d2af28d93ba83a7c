// Geometry loss, L2 loss and the ground-truth essential matrix (oanet-implementation.md §3.2,
// §3.4). Derivations: docs/derivations/losses.md.
#include "host/geometry/geometry_loss.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/geometry/episym.h"

namespace oanet {

template <class T>
void essential_from_pose(const T* R, const T* t, T* e) {
  // [t]× row-major: [[0, −t3, t2], [t3, 0, −t1], [−t2, t1, 0]].
  const double tx[9] = {0.0, -double(t[2]), double(t[1]), double(t[2]), 0.0, -double(t[0]),
                        -double(t[1]), double(t[0]), 0.0};
  double product[9];
  double norm2 = 0;
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < 3; ++l) {
      double v = 0;
      for (int m = 0; m < 3; ++m) v += tx[3 * k + m] * static_cast<double>(R[3 * m + l]);
      product[3 * k + l] = v;
      norm2 += v * v;
    }
  }
  OANET_CHECK(std::isfinite(norm2) && norm2 > 0.0,
              "essential_from_pose: [t]x R is zero or not finite (t = ", double(t[0]), ", ",
              double(t[1]), ", ", double(t[2]),
              "); the pair needs a finite, non-zero ground-truth translation");
  const double inv_norm = 1.0 / std::sqrt(norm2);
  for (int k = 0; k < 9; ++k) e[k] = static_cast<T>(product[k] * inv_norm);
}

template <class T>
T geometry_loss(const T* virt, const T* e_hat, std::int64_t batch, std::int64_t n_virtual,
                double margin, std::type_identity_t<T>* d_e_hat) {
  OANET_CHECK(batch > 0 && n_virtual > 0, "geometry_loss: batch (", batch, ") and n_virtual (",
              n_virtual, ") must be positive");
  const double scale = 1.0 / static_cast<double>(batch * n_virtual);  // the mean
  std::vector<T> distance(static_cast<std::size_t>(n_virtual));  // V
  std::vector<T> d_distance(static_cast<std::size_t>(n_virtual));  // V
  double total = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    const T* virt_b = virt + b * n_virtual * 4;  // V×4
    const T* e_b = e_hat + b * 9;                // 9
    episym(virt_b, e_b, n_virtual, distance.data());
    for (std::int64_t j = 0; j < n_virtual; ++j) {
      const double d = static_cast<double>(distance[j]);
      // min(d, margin): the gradient flows only where d is below the margin (ties have measure
      // zero; there the clamped branch is taken).
      const bool below = d < margin;
      total += below ? d : margin;
      d_distance[j] = static_cast<T>(below ? scale : 0.0);
    }
    if (d_e_hat) {
      T* d_e_b = d_e_hat + b * 9;  // 9
      std::fill(d_e_b, d_e_b + 9, T(0));
      episym_backward_e(virt_b, e_b, d_distance.data(), n_virtual, d_e_b);
    }
  }
  return static_cast<T>(total * scale);
}

template <class T>
T essential_l2_loss(const T* e_hat, const T* e_gt, std::int64_t batch) {
  OANET_CHECK(batch > 0, "essential_l2_loss: batch (", batch, ") must be positive");
  double total = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    double minus = 0, plus = 0;  // |ê − e|², |ê + e|²
    for (int k = 0; k < 9; ++k) {
      const double h = static_cast<double>(e_hat[9 * b + k]);
      const double g = static_cast<double>(e_gt[9 * b + k]);
      minus += (h - g) * (h - g);
      plus += (h + g) * (h + g);
    }
    total += std::min(minus, plus);
  }
  return static_cast<T>(total / static_cast<double>(batch));
}

#define OANET_INSTANTIATE_GEOMETRY_LOSS(T)                                                    \
  template void essential_from_pose<T>(const T*, const T*, T*);                               \
  template T geometry_loss<T>(const T*, const T*, std::int64_t, std::int64_t, double, T*);    \
  template T essential_l2_loss<T>(const T*, const T*, std::int64_t);
OANET_INSTANTIATE_GEOMETRY_LOSS(float)
OANET_INSTANTIATE_GEOMETRY_LOSS(double)
#undef OANET_INSTANTIATE_GEOMETRY_LOSS

}  // namespace oanet
