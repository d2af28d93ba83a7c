// Symmetric epipolar distance and its gradient with respect to e. Computed in double whatever T
// is (a few hundred to a few thousand points per sample), then stored as T.
//
// Per point, with x1 = (u1, v1, 1), x2 = (u2, v2, 1), E row-major from e:
//   r = x2ᵀ E x1,  a = (E x1)₀² + (E x1)₁² + ε,  b = (Eᵀ x2)₀² + (Eᵀ x2)₁² + ε,  d = r² (1/a + 1/b)
//   ∂d/∂E_kl = 2r(1/a + 1/b) x2_k x1_l − (r²/a²) · 2 (E x1)_k x1_l [k < 2]
//                                    − (r²/b²) · 2 (Eᵀ x2)_l x2_k [l < 2]
#include "host/geometry/episym.h"

#include <array>

namespace oanet {
namespace {

using Vec3 = std::array<double, 3>;

struct EpisymTerms {
  Vec3 x1, x2;
  Vec3 e_x1;   // E x1
  Vec3 et_x2;  // Eᵀ x2
  double r = 0, a = 0, b = 0;
};

template <class T>
EpisymTerms episym_terms(const T* p, const T* e, double eps) {
  EpisymTerms t;
  t.x1 = {static_cast<double>(p[0]), static_cast<double>(p[1]), 1.0};
  t.x2 = {static_cast<double>(p[2]), static_cast<double>(p[3]), 1.0};
  for (int k = 0; k < 3; ++k) {
    t.e_x1[k] = 0;
    t.et_x2[k] = 0;
    for (int l = 0; l < 3; ++l) {
      t.e_x1[k] += static_cast<double>(e[3 * k + l]) * t.x1[l];
      t.et_x2[k] += static_cast<double>(e[3 * l + k]) * t.x2[l];
    }
  }
  t.r = t.x2[0] * t.e_x1[0] + t.x2[1] * t.e_x1[1] + t.x2[2] * t.e_x1[2];
  t.a = t.e_x1[0] * t.e_x1[0] + t.e_x1[1] * t.e_x1[1] + eps;
  t.b = t.et_x2[0] * t.et_x2[0] + t.et_x2[1] * t.et_x2[1] + eps;
  return t;
}

}  // namespace

template <class T>
void episym(const T* xs, const T* e, std::int64_t n, T* d, double eps) {
  for (std::int64_t i = 0; i < n; ++i) {
    const EpisymTerms t = episym_terms(xs + 4 * i, e, eps);
    d[i] = static_cast<T>(t.r * t.r * (1.0 / t.a + 1.0 / t.b));
  }
}

template <class T>
void episym_backward_e(const T* xs, const T* e, const T* d_d, std::int64_t n, T* d_e, double eps) {
  std::array<double, 9> acc{};  // dL/dE, row-major
  for (std::int64_t i = 0; i < n; ++i) {
    const double g = static_cast<double>(d_d[i]);
    if (g == 0.0) continue;  // clamped geometry-loss points contribute nothing
    const EpisymTerms t = episym_terms(xs + 4 * i, e, eps);
    const double d_r = g * 2.0 * t.r * (1.0 / t.a + 1.0 / t.b);
    const double d_a = -g * t.r * t.r / (t.a * t.a);
    const double d_b = -g * t.r * t.r / (t.b * t.b);
    for (int k = 0; k < 3; ++k) {
      for (int l = 0; l < 3; ++l) {
        double v = d_r * t.x2[k] * t.x1[l];
        if (k < 2) v += d_a * 2.0 * t.e_x1[k] * t.x1[l];
        if (l < 2) v += d_b * 2.0 * t.et_x2[l] * t.x2[k];
        acc[3 * k + l] += v;
      }
    }
  }
  for (int k = 0; k < 9; ++k) d_e[k] += static_cast<T>(acc[k]);
}

template void episym<float>(const float*, const float*, std::int64_t, float*, double);
template void episym<double>(const double*, const double*, std::int64_t, double*, double);
template void episym_backward_e<float>(const float*, const float*, const float*, std::int64_t,
                                       float*, double);
template void episym_backward_e<double>(const double*, const double*, const double*, std::int64_t,
                                        double*, double);

}  // namespace oanet
