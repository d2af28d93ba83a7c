// episym against its formula and its gradient with respect to e against central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "host/geometry/episym.h"
#include "host/geometry/geometry_loss.h"
#include "tests/geometry/synthetic_pairs.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

TEST(Episym, MatchesFormulaOnOnePoint) {
  const std::vector<double> e = {0.1, -0.4, 0.3, 0.2, 0.05, -0.6, -0.3, 0.5, 0.1};
  const std::vector<double> xs = {0.2, -0.3, 0.4, 0.1};
  const double u1 = 0.2, v1 = -0.3, u2 = 0.4, v2 = 0.1;
  const double ex1[3] = {e[0] * u1 + e[1] * v1 + e[2], e[3] * u1 + e[4] * v1 + e[5],
                         e[6] * u1 + e[7] * v1 + e[8]};
  const double etx2[2] = {e[0] * u2 + e[3] * v2 + e[6], e[1] * u2 + e[4] * v2 + e[7]};
  const double r = u2 * ex1[0] + v2 * ex1[1] + ex1[2];
  const double expected = r * r *
                          (1 / (ex1[0] * ex1[0] + ex1[1] * ex1[1] + kEpisymEpsilon) +
                           1 / (etx2[0] * etx2[0] + etx2[1] * etx2[1] + kEpisymEpsilon));
  double d = 0;
  episym(xs.data(), e.data(), 1, &d);
  EXPECT_NEAR(d, expected, 1e-15 * expected);
}

TEST(Episym, IsZeroOnExactCorrespondencesAndSignInvariant) {
  const test::SyntheticPair pair = test::synthetic_pair(50, 1, 0.0);
  std::vector<double> e(9), minus_e(9), d(50), d_minus(50);
  essential_from_pose(pair.R.data(), pair.t.data(), e.data());
  for (int k = 0; k < 9; ++k) minus_e[k] = -e[k];
  episym(pair.xs.data(), e.data(), 50, d.data());
  episym(pair.xs.data(), minus_e.data(), 50, d_minus.data());
  for (int i = 0; i < 50; ++i) {
    EXPECT_LT(d[i], 1e-25);  // squared distance: double rounding of r ~1e-16, squared
    EXPECT_EQ(d[i], d_minus[i]);
  }
}

TEST(Episym, FloatAgreesWithDouble) {
  const test::SyntheticPair pair = test::synthetic_pair(100, 2, 1e-2);
  const std::vector<double> e = test::random_vector<double>(9, 3);
  std::vector<float> xs_f(pair.xs.begin(), pair.xs.end()), e_f(e.begin(), e.end()), d_f(100);
  std::vector<double> xs_rounded(xs_f.begin(), xs_f.end()), e_rounded(e_f.begin(), e_f.end());
  std::vector<double> d(100);
  episym(xs_f.data(), e_f.data(), 100, d_f.data());
  episym(xs_rounded.data(), e_rounded.data(), 100, d.data());
  // Same (float-rounded) inputs, computed in double inside: only the final rounding to float.
  EXPECT_LT(test::relative_error(d_f, d), 1e-7);
}

TEST(Episym, BackwardMatchesFiniteDifferences) {
  const test::SyntheticPair pair = test::synthetic_pair(60, 4, 5e-2);
  const std::vector<double> e = test::random_vector<double>(9, 5);
  const std::vector<double> d_d = test::random_vector<double>(60, 6);
  std::vector<double> analytic(9, 0.25), numeric(9);
  episym_backward_e(pair.xs.data(), e.data(), d_d.data(), 60, analytic.data());
  for (double& g : analytic) g -= 0.25;  // the backward accumulates
  const auto loss = [&](const std::vector<double>& ee) {
    std::vector<double> d(60);
    episym(pair.xs.data(), ee.data(), 60, d.data());
    double total = 0;
    for (int i = 0; i < 60; ++i) total += d_d[i] * d[i];
    return total;
  };
  const double step = 1e-6;
  for (int k = 0; k < 9; ++k) {
    std::vector<double> plus = e, minus = e;
    plus[k] += step;
    minus[k] -= step;
    numeric[k] = (loss(plus) - loss(minus)) / (2 * step);
  }
  // Rational function of e, step 1e-6 on entries of order 1: truncation ~1e-12, rounding ~1e-10.
  EXPECT_LT(test::relative_error(analytic, numeric), 1e-7);
}

TEST(Episym, EpsilonKeepsDegenerateLineFinite) {
  // E x1 has zero image-plane part: the published ε = 1e-15 bounds the first term.
  const std::vector<double> e = {0, 0, 0, 0, 0, 0, 0, 0, 1};
  const std::vector<double> xs = {0.3, 0.2, -0.1, 0.4};
  double d = 0;
  episym(xs.data(), e.data(), 1, &d);
  EXPECT_DOUBLE_EQ(d, 2.0 / kEpisymEpsilon);  // r = 1, both denominators ε
  std::vector<double> d_e(9, 0.0);
  const double one = 1.0;
  episym_backward_e(xs.data(), e.data(), &one, 1, d_e.data());
  for (double g : d_e) EXPECT_TRUE(std::isfinite(g));
}

}  // namespace
}  // namespace oanet
