// Ground-truth E, the clamped geometry loss with its gradient, and the L2 loss.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/geometry/episym.h"
#include "host/geometry/geometry_loss.h"
#include "tests/geometry/synthetic_pairs.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

TEST(EssentialFromPose, IsUnitCrossProductMatrixTimesRotation) {
  const test::SyntheticPair pair = test::synthetic_pair(1, 1, 0.0);
  std::vector<double> e(9);
  essential_from_pose(pair.R.data(), pair.t.data(), e.data());
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(pair.R.data());
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> E(e.data());
  Eigen::Matrix3d tx;
  tx << 0, -pair.t[2], pair.t[1], pair.t[2], 0, -pair.t[0], -pair.t[1], pair.t[0], 0;
  const Eigen::Matrix3d expected = tx * R / (tx * R).norm();
  EXPECT_LT((E - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(E.norm(), 1.0, 1e-15);
}

TEST(EssentialFromPose, RejectsZeroTranslation) {
  const std::vector<double> R = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t = {0, 0, 0};
  std::vector<double> e(9);
  EXPECT_THROW(essential_from_pose(R.data(), t.data(), e.data()), Error);
}

TEST(GeometryLoss, IsMeanOfClampedEpisym) {
  const std::int64_t batch = 2, n_virtual = 50;
  std::vector<double> virt, e_hat;
  for (std::uint32_t b = 0; b < batch; ++b) {
    const test::SyntheticPair pair = test::synthetic_pair(n_virtual, 10 + b, 0.2);
    virt.insert(virt.end(), pair.xs.begin(), pair.xs.end());
    std::vector<double> e(9);
    essential_from_pose(pair.R.data(), pair.t.data(), e.data());
    e_hat.insert(e_hat.end(), e.begin(), e.end());
  }
  const double margin = 0.01;  // low enough that some points are clamped and some are not
  double expected = 0;
  int clamped = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    std::vector<double> d(n_virtual);
    episym(virt.data() + b * n_virtual * 4, e_hat.data() + 9 * b, n_virtual, d.data());
    for (double v : d) {
      expected += std::min(v, margin);
      clamped += v >= margin ? 1 : 0;
    }
  }
  expected /= double(batch * n_virtual);
  ASSERT_GT(clamped, 0);
  ASSERT_LT(clamped, batch * n_virtual);
  EXPECT_NEAR(geometry_loss(virt.data(), e_hat.data(), batch, n_virtual, margin, nullptr),
              expected, 1e-15 * expected);
}

TEST(GeometryLoss, BackwardMatchesFiniteDifferences) {
  const std::int64_t batch = 2, n_virtual = 40;
  std::vector<double> virt;
  for (std::uint32_t b = 0; b < batch; ++b) {
    const test::SyntheticPair pair = test::synthetic_pair(n_virtual, 20 + b, 0.0);
    virt.insert(virt.end(), pair.xs.begin(), pair.xs.end());
  }
  const std::vector<double> e_hat = test::random_vector<double>(9 * batch, 22);
  const double margin = 0.05;
  std::vector<double> analytic(9 * batch, 7.0), numeric(9 * batch);
  geometry_loss(virt.data(), e_hat.data(), batch, n_virtual, margin, analytic.data());
  // A point this close to the margin would make the clamp's kink visible to the differences.
  for (std::int64_t b = 0; b < batch; ++b) {
    std::vector<double> d(n_virtual);
    episym(virt.data() + b * n_virtual * 4, e_hat.data() + 9 * b, n_virtual, d.data());
    for (double v : d) ASSERT_GT(std::abs(v - margin), 1e-4);
  }
  const double step = 1e-7;
  for (std::size_t k = 0; k < e_hat.size(); ++k) {
    std::vector<double> plus = e_hat, minus = e_hat;
    plus[k] += step;
    minus[k] -= step;
    numeric[k] = (geometry_loss(virt.data(), plus.data(), batch, n_virtual, margin, nullptr) -
                  geometry_loss(virt.data(), minus.data(), batch, n_virtual, margin, nullptr)) /
                 (2 * step);
  }
  // Smooth away from the margin; step 1e-7: truncation ~1e-14, rounding ~1e-9 of the gradient.
  EXPECT_LT(test::relative_error(analytic, numeric), 1e-6);
}

TEST(GeometryLoss, ClampedPointsHaveNoGradient) {
  const test::SyntheticPair pair = test::synthetic_pair(30, 30, 0.0);
  const std::vector<double> e_hat = test::random_vector<double>(9, 31);  // far from the true E
  std::vector<double> d(30), d_e(9);
  episym(pair.xs.data(), e_hat.data(), 30, d.data());
  const double margin = *std::min_element(d.begin(), d.end()) * 0.5;  // every point clamped
  EXPECT_DOUBLE_EQ(geometry_loss(pair.xs.data(), e_hat.data(), 1, 30, margin, d_e.data()), margin);
  for (double g : d_e) EXPECT_EQ(g, 0.0);
}

TEST(EssentialL2Loss, TakesTheCloserSign) {
  const std::vector<double> e_gt = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0};
  std::vector<double> e_hat = {-0.8, 0.6, 0, 0, 0, 0, 0, 0, 0, 0, 0.6, 0.8, 0, 0, 0, 0, 0, 0};
  // Sample 0: |ê + e|² = 0.04 + 0.36; sample 1: |ê − e|² = 0.16 + 0.64.
  EXPECT_NEAR(essential_l2_loss(e_hat.data(), e_gt.data(), 2), (0.4 + 0.8) / 2, 1e-15);
}

}  // namespace
}  // namespace oanet
