#include "host/data/pose_labels.h"

#include <cmath>

#include "host/core/error.h"

namespace oanet {

std::array<double, 9> unit_essential(const std::array<double, 9>& R,
                                     const std::array<double, 3>& t) {
  const double tx[9] = {0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0};  // [t]×
  std::array<double, 9> e{};
  double norm2 = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += tx[r * 3 + k] * R[k * 3 + c];
      e[r * 3 + c] = s;
      norm2 += s * s;
    }
  OANET_CHECK(norm2 > 0 && std::isfinite(norm2),
              "the relative translation is zero or not finite: no essential matrix exists");
  const double inv = 1.0 / std::sqrt(norm2);
  for (double& v : e) v *= inv;
  return e;
}

void episym_labels(const float* xs, std::int64_t n, const std::array<double, 9>& E, float* ys) {
  for (std::int64_t i = 0; i < n; ++i) {
    const double x1[3] = {xs[4 * i], xs[4 * i + 1], 1.0};
    const double x2[3] = {xs[4 * i + 2], xs[4 * i + 3], 1.0};
    double ex1[3], etx2[3];
    for (int r = 0; r < 3; ++r) {
      ex1[r] = E[r * 3] * x1[0] + E[r * 3 + 1] * x1[1] + E[r * 3 + 2] * x1[2];
      etx2[r] = E[r] * x2[0] + E[3 + r] * x2[1] + E[6 + r] * x2[2];
    }
    const double num = x2[0] * ex1[0] + x2[1] * ex1[1] + x2[2] * ex1[2];
    const double d = num * num * (1.0 / (ex1[0] * ex1[0] + ex1[1] * ex1[1]) +
                                  1.0 / (etx2[0] * etx2[0] + etx2[1] * etx2[1]));
    ys[i] = static_cast<float>(d);
  }
}

}  // namespace oanet
