// Pose errors as the published evaluation measures them (core/evaluation.py evaluate_R_t, §4.3):
// the geodesic rotation angle from quaternions and the sign-invariant angle between translation
// directions, both with the published 1e-15 clamps.
#pragma once
#include <array>

namespace oanet {

inline constexpr double kPoseErrorEps = 1e-15;

struct PoseError {
  double rotation = 0;     // radians, in [0, π]
  double translation = 0;  // radians, in [0, π/2]
};

// The failure value of the protocol: no pose could be estimated.
inline PoseError failed_pose_error() { return {3.14159265358979323846, 1.57079632679489661923}; }

// Unit quaternion (w, x, y, z) of a rotation by the symmetric 4×4 eigen method (the largest
// eigenvector of Bar-Itzhack's K; transformations.py quaternion_from_matrix, isprecise = False),
// sign fixed to w ≥ 0. |R| row-major. Also well defined for a not exactly orthonormal R.
std::array<double, 4> quaternion_from_matrix(const std::array<double, 9>& R);

// err_q = arccos(1 − 2 max(ε, 1 − (q·q_gt)²)) and err_t = arccos √(1 − max(ε, 1 − (t·t_gt)²)),
// quaternions and translations normalized with +ε in the denominator. |t| of any length.
PoseError pose_error(const std::array<double, 9>& R_gt, const std::array<double, 3>& t_gt,
                     const std::array<double, 9>& R, const std::array<double, 3>& t);

}  // namespace oanet
