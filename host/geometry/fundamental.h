// The transformations of the fundamental mode (oanet-implementation.md §5.3, §4.1), in double.
// Every 3×3 is row-major (Matrix3x3). The frames K (intrinsics) and T (Hartley normalisation) are
// affine maps of the image plane, last row [0, 0, 1]; a point x maps to M·(x, 1).
//
//   pixels        x_pix = K·x_cal              (x_cal: normalised by the intrinsics, the dump's xs)
//   Hartley       x̂ = T·x_pix                  (what the network sees in fundamental mode)
//   pixel F       F_pix = T2ᵀ F_n T1            (x_pix2ᵀ F_pix x_pix1 = 0)
//   essential     E = K2ᵀ F_pix K1 = K2ᵀ T2ᵀ F_n T1 K1
//   and back      F_pix = K2⁻ᵀ E K1⁻¹,  F_n = T2⁻ᵀ F_pix T1⁻¹
// Every matrix these return is scaled to unit Frobenius norm (the sign is kept): epipolar
// matrices are defined up to scale, and the published code unit-normalises E_gt, F_n and the E it
// evaluates.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "host/core/pair_frames.h"

namespace oanet {

// [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]. Throws oanet::Error unless fx, fy are finite and > 0 and
// cx, cy finite.
Matrix3x3 intrinsics_matrix(double fx, double fy, double cx, double cy);

// Hartley's normalisation of |n| points (x at points[i·stride], y at points[i·stride + 1]):
// T = [[s, 0, −s·mx], [0, s, −s·my], [0, 0, 1]] with (mx, my) the centroid and
// s = √2 / (mean distance to the centroid), so the mapped points have centroid 0 and mean
// distance √2. Throws oanet::Error when n < 1, a coordinate is not finite, or every point is the
// same (mean distance 0).
Matrix3x3 hartley_normalization(const double* points, std::int64_t n, std::int64_t stride = 2);

// M·(x, y, 1) for an affine |frame| (last row [0, 0, 1]).
std::array<double, 2> map_point(const Matrix3x3& frame, double x, double y);
// M⁻¹·(x, y, 1): the inverse of map_point. Throws oanet::Error if |frame| is not affine or is
// singular.
std::array<double, 2> unmap_point(const Matrix3x3& frame, double x, double y);

// F_pix = K2⁻ᵀ E K1⁻¹ (unit norm).
Matrix3x3 fundamental_from_essential(const Matrix3x3& E, const Matrix3x3& K1, const Matrix3x3& K2);
// E = K2ᵀ F_pix K1 (unit norm).
Matrix3x3 essential_from_fundamental(const Matrix3x3& F, const Matrix3x3& K1, const Matrix3x3& K2);
// F_n = T2⁻ᵀ F_pix T1⁻¹ (unit norm): the fundamental matrix in the Hartley frames.
Matrix3x3 normalize_fundamental(const Matrix3x3& F, const Matrix3x3& T1, const Matrix3x3& T2);
// F_pix = T2ᵀ F_n T1 (unit norm): the network's F in pixels.
Matrix3x3 denormalize_fundamental(const Matrix3x3& F_n, const Matrix3x3& T1, const Matrix3x3& T2);

// The two compositions the fundamental mode uses: the ground truth E to the network's frame
// (F_n = T2⁻ᵀ K2⁻ᵀ E K1⁻¹ T1⁻¹), and the network's F_n back to E (K2ᵀ T2ᵀ F_n T1 K1). Unit norm.
Matrix3x3 network_fundamental_from_essential(const Matrix3x3& E, const PairFrames& frames);
Matrix3x3 essential_from_network_fundamental(const Matrix3x3& F_n, const PairFrames& frames);

// What the logged L2 loss compares with E_gt (§3.4, ess_hat): |e_hat| (B×9) itself in essential
// mode (|frames| empty), each sample's F_n taken back to E in fundamental mode (|frames| B
// entries).
template <class T>
std::vector<T> essential_estimates(const T* e_hat, std::int64_t batch,
                                   const std::vector<PairFrames>& frames);

}  // namespace oanet
