// The weighted eight-point step on the host, shared by the CPU reference and the Vulkan path
// (the GPU computes XwX per sample, downloads 81 values, the host solves, uploads e).
//
// Per sample: X_i = [x2·x1, x2·y1, x2, y2·x1, y2·y1, y2, x1, y1, 1] (row-major expansion of
// x2ᵀ E x1), XwX = Σ_i w_i X_iᵀ X_i accumulated in double, e = unit eigenvector of the smallest
// eigenvalue (SelfAdjointEigenSolver), E row-major. Backward maps dL/de to dL/dXwX through the
// eigendecomposition (terms 1/(λ0 − λj)); see docs/derivations/eight_point.md.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace oanet {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

// Why a sample's eight-point problem has no meaningful answer; such a sample still gets a finite,
// defined result and a zero gradient, and is counted (docs/derivations/eight_point.md):
//   kNonFinite:     e = 0 (all nine entries), eigenvalues and eigenvectors 0. Every consumer stays
//                   finite: episym of E = 0 is 0, the L2 loss is 1.
//   kTooFewWeights, kDegenerateGap: e = the solver's unit eigenvector of the smallest eigenvalue
//                   (finite, a minimizer of eᵀ XwX e on the unit sphere, just not the unique one).
// The checks run in this order; the first that applies is reported.
enum class EightPointStatus : std::uint8_t {
  kOk,
  kNonFinite,        // NaN/Inf in XwX (from NaN coordinates or weights)
  kTooFewWeights,    // fewer than 8 non-zero weights (rank-deficient XwX)
  kDegenerateGap,    // smallest two eigenvalues (nearly) equal: the eigenvector is not unique
};

// The smallest two eigenvalues count as equal when λ1 − λ0 ≤ kEightPointRelativeGap · λ8. The
// backward has a 1/(λ0 − λ1) term; at this gap it amplifies double rounding (~1e-16 · λ8) to
// ~1e-6 in e, the limit where the gradient still means something.
inline constexpr double kEightPointRelativeGap = 1e-10;
// Fewer non-zero weights than this leave XwX with a null space of dimension ≥ 2.
inline constexpr std::int64_t kEightPointMinWeights = 8;

struct EightPointSolution {
  Vector9d e = Vector9d::Zero();  // unit norm, row-major E
  Vector9d eigenvalues = Vector9d::Zero();   // ascending
  Matrix9d eigenvectors = Matrix9d::Zero();  // columns, matching eigenvalues
  EightPointStatus status = EightPointStatus::kOk;
};

// X row of one correspondence (x1, y1, x2, y2).
Vector9d eight_point_row(double x1, double y1, double x2, double y2);

// XwX = Σ_i w_i X_iᵀ X_i over |n| points. |xs|: n×4 row-major; |w|: n. Accumulated in double.
template <class T>
Matrix9d weighted_gram(const T* xs, const T* w, std::int64_t n);

// dL/dw_i = X_i d_gram X_iᵀ. |d_gram| need not be symmetric. Overwrites |d_w| (n).
template <class T>
void weighted_gram_backward(const T* xs, const Matrix9d& d_gram, std::int64_t n, T* d_w);

// |n_weights_nonzero| is how many w_i > 0 entered the Gram (for the too-few-weights test).
EightPointSolution eight_point_solve(const Matrix9d& gram, std::int64_t n_weights_nonzero);

// dL/dXwX from dL/de for the normalized smallest eigenvector. Zero when status != kOk. The result
// is symmetric: dL/dA = sym(Σ_{j≥1} (v_jᵀ d_e)/(λ0 − λj) · v_j v0ᵀ), the gradient for symmetric
// perturbations of A (all weighted_gram_backward ever sees, since XwX = Σ w_i X_iᵀ X_i).
Matrix9d eight_point_backward(const EightPointSolution& solution, const Vector9d& d_e);

// How many of |w| (n) are > 0 (NaN counts as zero here; the Gram reports it as kNonFinite).
template <class T>
std::int64_t count_positive_weights(const T* w, std::int64_t n);

// One sample end to end: weighted_gram, then eight_point_solve. |xs|: n×4, |w|: n.
template <class T>
EightPointSolution weighted_eight_point(const T* xs, const T* w, std::int64_t n);

// One sample's backward end to end: dL/dw (n, overwrite) from dL/de (9). |xs|: n×4. Zero when the
// solution's status is not kOk.
template <class T>
void weighted_eight_point_backward(const T* xs, const EightPointSolution& solution, const T* d_e,
                                   std::int64_t n, T* d_w);

}  // namespace oanet
