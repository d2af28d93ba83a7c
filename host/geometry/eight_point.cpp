// The weighted eight-point step and its backward through the symmetric eigendecomposition.
// Derivation and the degenerate-input policy: docs/derivations/eight_point.md.
#include "host/geometry/eight_point.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace oanet {
namespace {

EightPointSolution non_finite_solution() {
  EightPointSolution solution;  // every field zero: e = 0, no eigen pairs
  solution.status = EightPointStatus::kNonFinite;
  return solution;
}

EightPointStatus classify(const Vector9d& eigenvalues, std::int64_t n_weights_nonzero) {
  if (n_weights_nonzero < kEightPointMinWeights) return EightPointStatus::kTooFewWeights;
  // XwX is positive semi-definite, so λ8 = max|λ|; λ8 ≤ 0 means XwX = 0 numerically.
  const double scale = eigenvalues(8);
  if (!(scale > 0.0) || eigenvalues(1) - eigenvalues(0) <= kEightPointRelativeGap * scale) {
    return EightPointStatus::kDegenerateGap;
  }
  return EightPointStatus::kOk;
}

}  // namespace

Vector9d eight_point_row(double x1, double y1, double x2, double y2) {
  Vector9d row;
  row << x2 * x1, x2 * y1, x2, y2 * x1, y2 * y1, y2, x1, y1, 1.0;
  return row;
}

template <class T>
Matrix9d weighted_gram(const T* xs, const T* w, std::int64_t n) {
  Matrix9d gram = Matrix9d::Zero();
  for (std::int64_t i = 0; i < n; ++i) {
    const T* p = xs + 4 * i;  // (x1, y1, x2, y2)
    const Vector9d row = eight_point_row(p[0], p[1], p[2], p[3]);
    gram.noalias() += static_cast<double>(w[i]) * (row * row.transpose());
  }
  return gram;
}

template <class T>
void weighted_gram_backward(const T* xs, const Matrix9d& d_gram, std::int64_t n, T* d_w) {
  for (std::int64_t i = 0; i < n; ++i) {
    const T* p = xs + 4 * i;  // (x1, y1, x2, y2)
    const Vector9d row = eight_point_row(p[0], p[1], p[2], p[3]);
    d_w[i] = static_cast<T>(row.dot(d_gram * row));
  }
}

EightPointSolution eight_point_solve(const Matrix9d& gram, std::int64_t n_weights_nonzero) {
  if (!gram.allFinite()) return non_finite_solution();
  // Only the lower triangle is read; XwX is symmetric by construction, so this equals
  // torch.symeig(upper=True) on the same matrix.
  Eigen::SelfAdjointEigenSolver<Matrix9d> solver(gram, Eigen::ComputeEigenvectors);
  if (solver.info() != Eigen::Success || !solver.eigenvalues().allFinite() ||
      !solver.eigenvectors().allFinite()) {
    return non_finite_solution();
  }
  EightPointSolution solution;
  solution.eigenvalues = solver.eigenvalues();
  solution.eigenvectors = solver.eigenvectors();
  const Vector9d v0 = solution.eigenvectors.col(0);
  solution.e = v0 / v0.norm();  // the solver's vectors are unit; this mirrors the published code
  solution.status = classify(solution.eigenvalues, n_weights_nonzero);
  return solution;
}

Matrix9d eight_point_backward(const EightPointSolution& solution, const Vector9d& d_e) {
  if (solution.status != EightPointStatus::kOk) return Matrix9d::Zero();
  const Matrix9d& v = solution.eigenvectors;
  const Vector9d v0 = v.col(0);
  // e = v0/|v0|: de = (I − e eᵀ)/|v0| dv0. The projection only removes the component along v0,
  // which the eigenvector derivative never has, so it reduces to the 1/|v0| factor below.
  const Vector9d d_v0 = (d_e - solution.e * solution.e.dot(d_e)) / v0.norm();
  // dv0 = Σ_{j≥1} v_j (v_jᵀ dA v0)/(λ0 − λj) ⇒ dL/dA = Σ_j c_j v_j v0ᵀ, c_j = v_jᵀ d_v0/(λ0 − λj).
  Vector9d coefficient = Vector9d::Zero();
  for (int j = 1; j < 9; ++j) {
    coefficient(j) = v.col(j).dot(d_v0) / (solution.eigenvalues(0) - solution.eigenvalues(j));
  }
  const Matrix9d d_gram = (v * coefficient) * v0.transpose();
  return 0.5 * (d_gram + d_gram.transpose());
}

template <class T>
std::int64_t count_positive_weights(const T* w, std::int64_t n) {
  std::int64_t count = 0;
  for (std::int64_t i = 0; i < n; ++i) count += w[i] > T(0) ? 1 : 0;
  return count;
}

template <class T>
EightPointSolution weighted_eight_point(const T* xs, const T* w, std::int64_t n) {
  return eight_point_solve(weighted_gram(xs, w, n), count_positive_weights(w, n));
}

template <class T>
void weighted_eight_point_backward(const T* xs, const EightPointSolution& solution, const T* d_e,
                                   std::int64_t n, T* d_w) {
  if (solution.status != EightPointStatus::kOk) {
    // Not X_iᵀ 0 X_i: a NaN coordinate would make that NaN.
    std::fill(d_w, d_w + n, T(0));
    return;
  }
  Vector9d d_e_double;
  for (int k = 0; k < 9; ++k) d_e_double(k) = static_cast<double>(d_e[k]);
  weighted_gram_backward(xs, eight_point_backward(solution, d_e_double), n, d_w);
}

#define OANET_INSTANTIATE_EIGHT_POINT(T)                                                      \
  template Matrix9d weighted_gram<T>(const T*, const T*, std::int64_t);                       \
  template void weighted_gram_backward<T>(const T*, const Matrix9d&, std::int64_t, T*);       \
  template std::int64_t count_positive_weights<T>(const T*, std::int64_t);                    \
  template EightPointSolution weighted_eight_point<T>(const T*, const T*, std::int64_t);      \
  template void weighted_eight_point_backward<T>(const T*, const EightPointSolution&, const T*, \
                                                 std::int64_t, T*);
OANET_INSTANTIATE_EIGHT_POINT(float)
OANET_INSTANTIATE_EIGHT_POINT(double)
#undef OANET_INSTANTIATE_EIGHT_POINT

}  // namespace oanet
