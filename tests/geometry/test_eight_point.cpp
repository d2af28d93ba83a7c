// The weighted eight-point step: the published X column order, the Gram in double, the smallest
// eigenvector, its backward against central finite differences in double through the whole chain
// w → XwX → e → loss, and the defined result of every degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "host/geometry/eight_point.h"
#include "host/geometry/geometry_loss.h"
#include "host/geometry/weights.h"
#include "tests/geometry/synthetic_pairs.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

// e with its sign flipped to agree with |reference| (eigenvectors have an arbitrary sign).
Vector9d aligned(const Vector9d& e, const Vector9d& reference) {
  return e.dot(reference) < 0 ? Vector9d(-e) : e;
}

// Central differences of L(w) = cᵀ e(w), e sign-aligned to e(w0), against the analytic gradient.
// Returns max|analytic − numeric| / max|numeric|.
double eight_point_gradient_error(const std::vector<double>& xs, const std::vector<double>& w,
                                  const Vector9d& c, double step) {
  const auto n = static_cast<std::int64_t>(w.size());
  const EightPointSolution base = weighted_eight_point(xs.data(), w.data(), n);
  EXPECT_EQ(base.status, EightPointStatus::kOk);
  std::vector<double> analytic(w.size());
  weighted_eight_point_backward(xs.data(), base, c.data(), n, analytic.data());
  std::vector<double> numeric(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    std::vector<double> plus = w, minus = w;
    plus[i] += step;
    minus[i] -= step;
    const Vector9d e_plus = aligned(weighted_eight_point(xs.data(), plus.data(), n).e, base.e);
    const Vector9d e_minus = aligned(weighted_eight_point(xs.data(), minus.data(), n).e, base.e);
    numeric[i] = c.dot(e_plus - e_minus) / (2 * step);
  }
  return test::relative_error(analytic, numeric);
}

TEST(EightPoint, RowIsPublishedExpansionOfEpipolarConstraint) {
  const std::vector<double> e = test::random_vector<double>(9, 1);
  const double x1 = 0.3, y1 = -0.7, x2 = 0.11, y2 = 0.52;
  double expected = 0;  // x2ᵀ E x1 with E row-major
  const double p1[3] = {x1, y1, 1}, p2[3] = {x2, y2, 1};
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) expected += p2[k] * e[3 * k + l] * p1[l];
  const Vector9d row = eight_point_row(x1, y1, x2, y2);
  EXPECT_NEAR(row.dot(Eigen::Map<const Vector9d>(e.data())), expected, 1e-15);
  EXPECT_DOUBLE_EQ(row(0), x2 * x1);  // [x2·x1, x2·y1, x2, y2·x1, y2·y1, y2, x1, y1, 1]
  EXPECT_DOUBLE_EQ(row(2), x2);
  EXPECT_DOUBLE_EQ(row(6), x1);
  EXPECT_DOUBLE_EQ(row(8), 1.0);
}

TEST(EightPoint, FloatGramIsAccumulatedInDouble) {
  const std::int64_t n = 2000;
  const std::vector<float> xs = test::random_vector<float>(4 * n, 2);
  const std::vector<float> w = test::random_vector<float>(n, 3, 0.0, 1.0);
  Matrix9d expected = Matrix9d::Zero();
  for (std::int64_t i = 0; i < n; ++i) {
    const Vector9d row = eight_point_row(xs[4 * i], xs[4 * i + 1], xs[4 * i + 2], xs[4 * i + 3]);
    expected += double(w[i]) * row * row.transpose();
  }
  // Same float inputs, double sums in a different order: only double rounding separates them.
  EXPECT_LT((weighted_gram(xs.data(), w.data(), n) - expected).cwiseAbs().maxCoeff() /
                expected.cwiseAbs().maxCoeff(),
            1e-13);
}

TEST(EightPoint, FloatInputsSolveExactlyLikeTheirDoubleValues) {
  // The float path converts each input to double before any arithmetic: identical results.
  const test::SyntheticPair pair = test::synthetic_pair(60, 7, 1e-2);
  const std::vector<float> xs_f(pair.xs.begin(), pair.xs.end());
  const std::vector<float> w_f = test::random_vector<float>(60, 8, 0.0, 1.0);
  const std::vector<double> xs_d(xs_f.begin(), xs_f.end()), w_d(w_f.begin(), w_f.end());
  const EightPointSolution s_f = weighted_eight_point(xs_f.data(), w_f.data(), 60);
  const EightPointSolution s_d = weighted_eight_point(xs_d.data(), w_d.data(), 60);
  EXPECT_EQ(s_f.e, s_d.e);
  const std::vector<float> d_e_f = test::random_vector<float>(9, 9);
  const std::vector<double> d_e_d(d_e_f.begin(), d_e_f.end());
  std::vector<float> d_w_f(60);
  std::vector<double> d_w_d(60);
  weighted_eight_point_backward(xs_f.data(), s_f, d_e_f.data(), 60, d_w_f.data());
  weighted_eight_point_backward(xs_d.data(), s_d, d_e_d.data(), 60, d_w_d.data());
  // Only the final rounding of dL/dw to float differs.
  EXPECT_LT(test::relative_error(d_w_f, d_w_d), 1e-7);
}

TEST(EightPoint, RecoversTrueEssentialFromNoiselessPoints) {
  const test::SyntheticPair pair = test::synthetic_pair(50, 4, 0.0);
  const std::vector<double> w(50, 0.7);
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 50);
  ASSERT_EQ(s.status, EightPointStatus::kOk);
  Vector9d e_true;
  essential_from_pose(pair.R.data(), pair.t.data(), e_true.data());
  EXPECT_NEAR(s.e.norm(), 1.0, 1e-14);
  // Exact data: only double rounding, amplified by the eigenvalue gap, remains.
  EXPECT_LT((aligned(s.e, e_true) - e_true).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(s.eigenvalues(0), 1e-12 * s.eigenvalues(8));
  for (int k = 1; k < 9; ++k) EXPECT_LE(s.eigenvalues(k - 1), s.eigenvalues(k));
}

TEST(EightPoint, GramBackwardIsExactForNonSymmetricGradient) {
  const std::int64_t n = 7;
  const std::vector<double> xs = test::random_vector<double>(4 * n, 5);
  Matrix9d d_gram;
  const std::vector<double> g = test::random_vector<double>(81, 6);
  for (int k = 0; k < 81; ++k) d_gram(k / 9, k % 9) = g[k];
  std::vector<double> d_w(n);
  weighted_gram_backward(xs.data(), d_gram, n, d_w.data());
  // L(w) = Σ_ab G_ab XwX_ab is linear in w: L(e_i) is dL/dw_i exactly.
  for (std::int64_t i = 0; i < n; ++i) {
    std::vector<double> unit(n, 0.0);
    unit[i] = 1.0;
    const double expected = (d_gram.cwiseProduct(weighted_gram(xs.data(), unit.data(), n))).sum();
    EXPECT_NEAR(d_w[i], expected, 1e-13 * std::abs(expected) + 1e-14);
  }
}

TEST(EightPoint, BackwardMatchesFiniteDifferencesOnWellConditionedProblems) {
  for (std::uint32_t seed = 10; seed < 13; ++seed) {
    const test::SyntheticPair pair = test::synthetic_pair(40, seed, 1e-2);
    const std::vector<double> w = test::random_vector<double>(40, seed + 100, 0.2, 1.0);
    const std::vector<double> c = test::random_vector<double>(9, seed + 200);
    // Step 1e-4 on weights of order 1 balances truncation (∝ step²) against the solver's rounding
    // (∝ 1/(step · relative gap), the gap here ~1e-3): both ~1e-8 of the gradient.
    EXPECT_LT(eight_point_gradient_error(pair.xs, w, Eigen::Map<const Vector9d>(c.data()), 1e-4),
              1e-7)
        << "seed " << seed;
  }
}

TEST(EightPoint, BackwardMatchesFiniteDifferencesNearDegeneracy) {
  // Seven points carry real weight; three more weigh 1e-5, so λ1 − λ0 is ~1e-6 of λ8: the
  // 1/(λ0 − λ1) term dominates the gradient (still far above kEightPointRelativeGap).
  const test::SyntheticPair pair = test::synthetic_pair(10, 20, 1e-2);
  std::vector<double> w = {0.9, 0.8, 0.7, 0.6, 0.5, 0.6, 0.7, 1e-5, 2e-5, 1.5e-5};
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 10);
  ASSERT_EQ(s.status, EightPointStatus::kOk);
  const double relative_gap = (s.eigenvalues(1) - s.eigenvalues(0)) / s.eigenvalues(8);
  EXPECT_LT(relative_gap, 1e-4);
  EXPECT_GT(relative_gap, 1e3 * kEightPointRelativeGap);
  const std::vector<double> c = test::random_vector<double>(9, 21);
  // The function bends on the scale of the small weights (1e-5), so the step must be far below
  // it; at step 1e-8 truncation and rounding (amplified by 1/gap) both stay near 1e-5 relative.
  EXPECT_LT(eight_point_gradient_error(pair.xs, w, Eigen::Map<const Vector9d>(c.data()), 1e-8),
            3e-5);
}

TEST(EightPoint, BackwardThroughGeometryLossMatchesFiniteDifferences) {
  // The whole host chain of a training step: logits → w → XwX → e → clamped geometry loss.
  const std::int64_t n = 30, n_virtual = 25;
  const test::SyntheticPair pair = test::synthetic_pair(n, 30, 2e-2);
  const test::SyntheticPair virt = test::synthetic_pair(n_virtual, 30, 0.0);  // same pose, exact
  const std::vector<double> logits = test::random_vector<double>(n, 31, 0.3, 2.0);
  const auto loss = [&](const std::vector<double>& z, std::vector<double>* d_z) {
    std::vector<double> w(n);
    relu_tanh(z.data(), n, w.data());
    const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), n);
    Vector9d d_e;
    const double value = geometry_loss(virt.xs.data(), s.e.data(), 1, n_virtual, 0.1, d_e.data());
    if (d_z) {
      std::vector<double> d_w(n);
      weighted_eight_point_backward(pair.xs.data(), s, d_e.data(), n, d_w.data());
      relu_tanh_backward(z.data(), d_w.data(), n, d_z->data());
    }
    return value;
  };
  std::vector<double> analytic(n), numeric(n);
  loss(logits, &analytic);
  const double step = 1e-4;  // as in the eight-point check: truncation and rounding ~1e-8
  for (std::int64_t i = 0; i < n; ++i) {
    std::vector<double> plus = logits, minus = logits;
    plus[i] += step;
    minus[i] -= step;
    numeric[i] = (loss(plus, nullptr) - loss(minus, nullptr)) / (2 * step);
  }
  // Sign-invariant loss, smooth here (no point near the margin): 1e-6 relative.
  EXPECT_LT(test::relative_error(analytic, numeric), 1e-6);
}

void expect_finite_zero_gradient(const std::vector<double>& xs, const std::vector<double>& w,
                                 const EightPointSolution& s) {
  EXPECT_TRUE(s.e.allFinite());
  EXPECT_TRUE(s.eigenvalues.allFinite());
  EXPECT_TRUE(s.eigenvectors.allFinite());
  const std::vector<double> d_e = test::random_vector<double>(9, 40);
  std::vector<double> d_w(w.size(), 1.0);
  weighted_eight_point_backward(xs.data(), s, d_e.data(), static_cast<std::int64_t>(w.size()),
                                d_w.data());
  for (double g : d_w) EXPECT_EQ(g, 0.0);
}

TEST(EightPointDegenerate, AllWeightsZeroGiveUnitVectorAndZeroGradient) {
  const test::SyntheticPair pair = test::synthetic_pair(20, 41, 1e-2);
  const std::vector<double> w(20, 0.0);
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 20);
  EXPECT_EQ(s.status, EightPointStatus::kTooFewWeights);
  EXPECT_NEAR(s.e.norm(), 1.0, 1e-14);
  expect_finite_zero_gradient(pair.xs, w, s);
}

TEST(EightPointDegenerate, SevenNonZeroWeightsAreTooFew) {
  const test::SyntheticPair pair = test::synthetic_pair(20, 42, 1e-2);
  std::vector<double> w(20, 0.0);
  for (int i = 0; i < 7; ++i) w[i] = 0.5;
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 20);
  EXPECT_EQ(s.status, EightPointStatus::kTooFewWeights);
  EXPECT_NEAR(s.e.norm(), 1.0, 1e-14);
  expect_finite_zero_gradient(pair.xs, w, s);
  w[7] = 0.5;  // the eighth weight makes the problem well posed
  EXPECT_EQ(weighted_eight_point(pair.xs.data(), w.data(), 20).status, EightPointStatus::kOk);
}

TEST(EightPointDegenerate, DuplicatePointsLeaveNoUniqueAnswer) {
  // 30 weighted points at only 5 distinct positions: rank 5, λ0 = λ1 = 0.
  const test::SyntheticPair distinct = test::synthetic_pair(5, 43, 1e-2);
  std::vector<double> xs;
  for (int i = 0; i < 30; ++i)
    for (int k = 0; k < 4; ++k) xs.push_back(distinct.xs[4 * (i % 5) + k]);
  const std::vector<double> w(30, 0.8);
  const EightPointSolution s = weighted_eight_point(xs.data(), w.data(), 30);
  EXPECT_EQ(s.status, EightPointStatus::kDegenerateGap);
  EXPECT_NEAR(s.e.norm(), 1.0, 1e-14);
  expect_finite_zero_gradient(xs, w, s);
}

TEST(EightPointDegenerate, NanCoordinateGivesZeroVector) {
  test::SyntheticPair pair = test::synthetic_pair(20, 44, 1e-2);
  pair.xs[13] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> w(20, 0.5);
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 20);
  EXPECT_EQ(s.status, EightPointStatus::kNonFinite);
  EXPECT_EQ(s.e, Vector9d::Zero());
  expect_finite_zero_gradient(pair.xs, w, s);
  // E = 0 keeps the losses finite: episym 0 everywhere, L2 loss 1.
  const test::SyntheticPair virt = test::synthetic_pair(20, 44, 0.0);
  Vector9d d_e;
  EXPECT_EQ(geometry_loss(virt.xs.data(), s.e.data(), 1, 20, 0.1, d_e.data()), 0.0);
  EXPECT_TRUE(d_e.allFinite());
  Vector9d e_gt;
  essential_from_pose(pair.R.data(), pair.t.data(), e_gt.data());
  EXPECT_NEAR(essential_l2_loss(s.e.data(), e_gt.data(), 1), 1.0, 1e-15);
}

TEST(EightPointDegenerate, InfiniteWeightGivesZeroVector) {
  const test::SyntheticPair pair = test::synthetic_pair(20, 45, 1e-2);
  std::vector<double> w(20, 0.5);
  w[3] = std::numeric_limits<double>::infinity();
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 20);
  EXPECT_EQ(s.status, EightPointStatus::kNonFinite);
  EXPECT_EQ(s.e, Vector9d::Zero());
  expect_finite_zero_gradient(pair.xs, w, s);
}

TEST(EightPointDegenerate, NearlyEqualSmallestEigenvaluesAreFlagged) {
  // A Gram with known eigenpairs: random orthogonal basis, λ = (1, 1 + gap, 2, …, 8).
  const std::vector<double> r = test::random_vector<double>(81, 46);
  const Eigen::HouseholderQR<Matrix9d> qr(Eigen::Map<const Matrix9d>(r.data()));
  const Matrix9d basis = qr.householderQ();
  for (double gap : {0.0, 1e-14, 1e-11}) {
    Vector9d lambda;
    lambda << 1, 1 + gap, 2, 3, 4, 5, 6, 7, 8;
    const Matrix9d gram = basis * lambda.asDiagonal() * basis.transpose();
    const EightPointSolution s = eight_point_solve(gram, 100);
    EXPECT_EQ(s.status, EightPointStatus::kDegenerateGap) << "gap " << gap;
    EXPECT_TRUE(s.e.allFinite());
    const Vector9d d_e = Vector9d::Ones();
    EXPECT_EQ(eight_point_backward(s, d_e), Matrix9d::Zero());
  }
  Vector9d lambda;
  lambda << 1, 1 + 1e-8, 2, 3, 4, 5, 6, 7, 8;  // gap 1.25e-9 of λ8: resolved, above the limit
  const Matrix9d gram = basis * lambda.asDiagonal() * basis.transpose();
  const EightPointSolution s = eight_point_solve(gram, 100);
  EXPECT_EQ(s.status, EightPointStatus::kOk);
  EXPECT_TRUE(eight_point_backward(s, Vector9d::Ones()).allFinite());
}

TEST(EightPoint, BackwardIsSymmetric) {
  const test::SyntheticPair pair = test::synthetic_pair(30, 50, 1e-2);
  const std::vector<double> w(30, 0.6);
  const EightPointSolution s = weighted_eight_point(pair.xs.data(), w.data(), 30);
  const Matrix9d d_gram = eight_point_backward(s, Vector9d::LinSpaced(-1, 1));
  EXPECT_LT((d_gram - d_gram.transpose()).cwiseAbs().maxCoeff(), 1e-15 * d_gram.norm());
}

TEST(Weights, ReluTanhAndItsBackward) {
  const std::vector<double> z = {-2.0, -1e-9, 0.0, 1e-3, 0.5, 4.0};
  std::vector<double> w(z.size()), d_z(z.size());
  const std::vector<double> ones(z.size(), 1.0);
  relu_tanh(z.data(), 6, w.data());
  relu_tanh_backward(z.data(), ones.data(), 6, d_z.data());
  for (std::size_t i = 0; i < z.size(); ++i) {
    EXPECT_EQ(w[i], z[i] > 0 ? std::tanh(z[i]) : 0.0);
    EXPECT_EQ(d_z[i], z[i] > 0 ? 1 - std::tanh(z[i]) * std::tanh(z[i]) : 0.0);
  }
}

}  // namespace
}  // namespace oanet
