// The fundamental-mode frames and conversions. Formulas: fundamental.h.
#include "host/geometry/fundamental.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "base/error.h"

namespace oanet {
namespace {

using Matrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Matrix3 to_eigen(const Matrix3x3& m) { return Eigen::Map<const Matrix3>(m.data()); }

// Unit Frobenius norm. A zero matrix stays zero: it is the eight-point step's defined answer for
// a sample without a solution, and every consumer treats it as such.
Matrix3x3 unit_norm(const Matrix3& m) {
  const double norm = m.norm();
  const Matrix3 scaled = norm > 0.0 && std::isfinite(norm) ? Matrix3(m / norm) : m;
  Matrix3x3 out{};
  Eigen::Map<Matrix3>(out.data()) = scaled;
  return out;
}

void check_affine(const Matrix3x3& frame) {
  OANET_CHECK(frame[6] == 0.0 && frame[7] == 0.0 && frame[8] == 1.0,
              "an image frame must be affine (last row 0 0 1), got last row ", frame[6], " ",
              frame[7], " ", frame[8]);
}

Matrix3 inverse_of_frame(const Matrix3x3& frame) {
  check_affine(frame);
  const double det = frame[0] * frame[4] - frame[1] * frame[3];
  OANET_CHECK(std::isfinite(det) && det != 0.0, "an image frame is singular (determinant ", det,
              "): its scale is zero or not finite");
  return to_eigen(frame).inverse();
}

}  // namespace

Matrix3x3 intrinsics_matrix(double fx, double fy, double cx, double cy) {
  OANET_CHECK(std::isfinite(fx) && std::isfinite(fy) && fx > 0.0 && fy > 0.0,
              "the focal lengths must be finite and positive, got fx ", fx, ", fy ", fy);
  OANET_CHECK(std::isfinite(cx) && std::isfinite(cy), "the principal point must be finite, got (",
              cx, ", ", cy, ")");
  return {fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0};
}

Matrix3x3 hartley_normalization(const double* points, std::int64_t n, std::int64_t stride) {
  OANET_CHECK(n >= 1, "Hartley normalisation needs at least one point, got ", n);
  double mx = 0, my = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const double x = points[i * stride], y = points[i * stride + 1];
    OANET_CHECK(std::isfinite(x) && std::isfinite(y), "point ", i, " is (", x, ", ", y,
                "): Hartley normalisation needs finite coordinates");
    mx += x;
    my += y;
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double mean_distance = 0;
  for (std::int64_t i = 0; i < n; ++i)
    mean_distance += std::hypot(points[i * stride] - mx, points[i * stride + 1] - my);
  mean_distance /= static_cast<double>(n);
  // Identical points leave a centroid that rounding puts ~1e-16 relative off them: that spread is
  // no spread.
  const double spread_floor = 1e-12 * std::max({1.0, std::abs(mx), std::abs(my)});
  OANET_CHECK(mean_distance > spread_floor, "all ", n, " points are at (", mx, ", ", my,
              "): Hartley normalisation needs points that are not all the same");
  const double s = std::sqrt(2.0) / mean_distance;
  return {s, 0.0, -s * mx, 0.0, s, -s * my, 0.0, 0.0, 1.0};
}

std::array<double, 2> map_point(const Matrix3x3& frame, double x, double y) {
  check_affine(frame);
  return {frame[0] * x + frame[1] * y + frame[2], frame[3] * x + frame[4] * y + frame[5]};
}

std::array<double, 2> unmap_point(const Matrix3x3& frame, double x, double y) {
  const Matrix3 inverse = inverse_of_frame(frame);
  return {inverse(0, 0) * x + inverse(0, 1) * y + inverse(0, 2),
          inverse(1, 0) * x + inverse(1, 1) * y + inverse(1, 2)};
}

Matrix3x3 fundamental_from_essential(const Matrix3x3& E, const Matrix3x3& K1, const Matrix3x3& K2) {
  return unit_norm(inverse_of_frame(K2).transpose() * to_eigen(E) * inverse_of_frame(K1));
}

Matrix3x3 essential_from_fundamental(const Matrix3x3& F, const Matrix3x3& K1, const Matrix3x3& K2) {
  check_affine(K1);
  check_affine(K2);
  return unit_norm(to_eigen(K2).transpose() * to_eigen(F) * to_eigen(K1));
}

Matrix3x3 normalize_fundamental(const Matrix3x3& F, const Matrix3x3& T1, const Matrix3x3& T2) {
  return unit_norm(inverse_of_frame(T2).transpose() * to_eigen(F) * inverse_of_frame(T1));
}

Matrix3x3 denormalize_fundamental(const Matrix3x3& F_n, const Matrix3x3& T1, const Matrix3x3& T2) {
  check_affine(T1);
  check_affine(T2);
  return unit_norm(to_eigen(T2).transpose() * to_eigen(F_n) * to_eigen(T1));
}

Matrix3x3 network_fundamental_from_essential(const Matrix3x3& E, const PairFrames& frames) {
  return normalize_fundamental(fundamental_from_essential(E, frames.K1, frames.K2), frames.T1,
                               frames.T2);
}

Matrix3x3 essential_from_network_fundamental(const Matrix3x3& F_n, const PairFrames& frames) {
  return essential_from_fundamental(denormalize_fundamental(F_n, frames.T1, frames.T2), frames.K1,
                                    frames.K2);
}

template <class T>
std::vector<T> essential_estimates(const T* e_hat, std::int64_t batch,
                                   const std::vector<PairFrames>& frames) {
  std::vector<T> out(e_hat, e_hat + 9 * batch);
  if (frames.empty()) return out;
  OANET_CHECK(static_cast<std::int64_t>(frames.size()) == batch, "the batch has ", frames.size(),
              " fundamental-mode frames for ", batch, " pairs");
  for (std::int64_t b = 0; b < batch; ++b) {
    Matrix3x3 F_n{};
    for (int k = 0; k < 9; ++k) F_n[k] = static_cast<double>(e_hat[9 * b + k]);
    const Matrix3x3 E = essential_from_network_fundamental(F_n, frames[b]);
    for (int k = 0; k < 9; ++k) out[9 * b + k] = static_cast<T>(E[k]);
  }
  return out;
}

template std::vector<float> essential_estimates<float>(const float*, std::int64_t,
                                                       const std::vector<PairFrames>&);
template std::vector<double> essential_estimates<double>(const double*, std::int64_t,
                                                         const std::vector<PairFrames>&);

}  // namespace oanet
