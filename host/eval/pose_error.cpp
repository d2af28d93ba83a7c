#include "host/eval/pose_error.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace oanet {

std::array<double, 4> quaternion_from_matrix(const std::array<double, 9>& R) {
  const double m00 = R[0], m01 = R[1], m02 = R[2];
  const double m10 = R[3], m11 = R[4], m12 = R[5];
  const double m20 = R[6], m21 = R[7], m22 = R[8];
  // Rows/columns ordered (x, y, z, w) as in the published formula.
  Eigen::Matrix4d K;
  K << m00 - m11 - m22, m01 + m10, m02 + m20, m21 - m12,  //
      m01 + m10, m11 - m00 - m22, m12 + m21, m02 - m20,   //
      m02 + m20, m12 + m21, m22 - m00 - m11, m10 - m01,   //
      m21 - m12, m02 - m20, m10 - m01, m00 + m11 + m22;
  K /= 3.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(K);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);  // largest eigenvalue (ascending order)
  std::array<double, 4> q = {v[3], v[0], v[1], v[2]};
  if (q[0] < 0)
    for (double& c : q) c = -c;
  return q;
}

PoseError pose_error(const std::array<double, 9>& R_gt, const std::array<double, 3>& t_gt,
                     const std::array<double, 9>& R, const std::array<double, 3>& t) {
  const std::array<double, 4> q_gt = quaternion_from_matrix(R_gt), q = quaternion_from_matrix(R);
  auto norm = [](const auto& v) {
    double s = 0;
    for (double c : v) s += c * c;
    return std::sqrt(s);
  };
  const double nq = norm(q) + kPoseErrorEps, nq_gt = norm(q_gt) + kPoseErrorEps;
  double dot_q = 0;
  for (int i = 0; i < 4; ++i) dot_q += (q[i] / nq) * (q_gt[i] / nq_gt);
  const double loss_q = std::max(kPoseErrorEps, 1.0 - dot_q * dot_q);

  const double nt = norm(t) + kPoseErrorEps, nt_gt = norm(t_gt) + kPoseErrorEps;
  double dot_t = 0;
  for (int i = 0; i < 3; ++i) dot_t += (t[i] / nt) * (t_gt[i] / nt_gt);
  const double loss_t = std::max(kPoseErrorEps, 1.0 - dot_t * dot_t);
  // The clamps keep both arguments inside [−1, 1] up to rounding; clamp that rounding too so an
  // error is never NaN.
  PoseError e;
  e.rotation = std::acos(std::clamp(1.0 - 2.0 * loss_q, -1.0, 1.0));
  e.translation = std::acos(std::clamp(std::sqrt(1.0 - loss_t), -1.0, 1.0));
  return e;
}

}  // namespace oanet
