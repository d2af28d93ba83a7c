// The fundamental-mode transformations (host/geometry/fundamental.h): each one against a case
// computed by hand, then the round trips and the epipolar constraint through every frame.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/geometry/episym.h"
#include "host/geometry/fundamental.h"
#include "host/geometry/geometry_loss.h"
#include "tests/geometry/synthetic_pairs.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

void expect_matrix_near(const Matrix3x3& actual, const Matrix3x3& expected, double tol) {
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(actual[k], expected[k], tol) << "entry " << k;
}

Matrix3x3 scaled(Matrix3x3 m, double s) {
  for (double& v : m) v *= s;
  return m;
}

// E = [t]× R for R = I, t = (0, 0, 1).
constexpr Matrix3x3 kForwardMotionE = {0, -1, 0, 1, 0, 0, 0, 0, 0};

TEST(Intrinsics, BuildsKFromFocalAndPrincipalPoint) {
  expect_matrix_near(intrinsics_matrix(800, 700, 320.5, 240.25),
                     {800, 0, 320.5, 0, 700, 240.25, 0, 0, 1}, 0);
}

TEST(Intrinsics, RejectsFocalLengthsThatAreNotPositiveAndFinite) {
  test::expect_error_naming([] { intrinsics_matrix(0, 700, 1, 1); }, {"focal", "fx 0"});
  test::expect_error_naming([] { intrinsics_matrix(800, NAN, 1, 1); }, {"focal", "fy nan"});
  test::expect_error_naming([] { intrinsics_matrix(800, 800, INFINITY, 1); }, {"principal"});
}

TEST(Hartley, UnitSquareAroundOneOneIsOnlyShifted) {
  // Centroid (1, 1), every point √2 from it: s = √2 / √2 = 1.
  const std::vector<double> points = {0, 0, 2, 0, 0, 2, 2, 2};
  expect_matrix_near(hartley_normalization(points.data(), 4), {1, 0, -1, 0, 1, -1, 0, 0, 1}, 1e-15);
}

TEST(Hartley, TwoPointsGetMeanDistanceSqrtTwo) {
  // Centroid (12, 10), distances 2: s = √2 / 2; x̂ = s·x − s·12.
  const std::vector<double> points = {10, 10, 14, 10};
  const double s = std::sqrt(2.0) / 2;
  const Matrix3x3 T = hartley_normalization(points.data(), 2);
  expect_matrix_near(T, {s, 0, -12 * s, 0, s, -10 * s, 0, 0, 1}, 1e-14);
  const auto a = map_point(T, 10, 10), b = map_point(T, 14, 10);
  EXPECT_NEAR(a[0], -std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(b[0], std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(a[1], 0, 1e-14);
}

TEST(Hartley, StrideReadsTheFirstTwoOfEveryRow) {
  // n×4 rows (x1, y1, x2, y2): stride 4 sees (0, 0), (2, 0), (0, 2), (2, 2) and ignores the rest.
  const std::vector<double> rows = {0, 0, 9, 9, 2, 0, 9, 9, 0, 2, 9, 9, 2, 2, 9, 9};
  expect_matrix_near(hartley_normalization(rows.data(), 4, 4), {1, 0, -1, 0, 1, -1, 0, 0, 1},
                     1e-15);
}

TEST(Hartley, MappedPointsHaveCentroidZeroAndMeanDistanceSqrtTwo) {
  const test::SyntheticPair pair = test::synthetic_pair(50, 3, 0.0);
  std::vector<double> pixels;
  for (std::size_t i = 0; i < 50; ++i) {
    pixels.push_back(600 * pair.xs[4 * i] + 320);
    pixels.push_back(600 * pair.xs[4 * i + 1] + 240);
  }
  const Matrix3x3 T = hartley_normalization(pixels.data(), 50);
  double mx = 0, my = 0, distance = 0;
  for (std::size_t i = 0; i < 50; ++i) {
    const auto p = map_point(T, pixels[2 * i], pixels[2 * i + 1]);
    mx += p[0] / 50;
    my += p[1] / 50;
    distance += std::hypot(p[0], p[1]) / 50;
  }
  EXPECT_NEAR(mx, 0, 1e-12);
  EXPECT_NEAR(my, 0, 1e-12);
  EXPECT_NEAR(distance, std::sqrt(2.0), 1e-12);
}

TEST(Hartley, RejectsNoPointsCoincidentPointsAndNonFiniteOnes) {
  const std::vector<double> same = {3, 4, 3, 4, 3, 4};
  test::expect_error_naming([&] { hartley_normalization(same.data(), 3); }, {"all 3 points"});
  test::expect_error_naming([&] { hartley_normalization(same.data(), 0); }, {"at least one"});
  const std::vector<double> bad = {0, 0, NAN, 1};
  test::expect_error_naming([&] { hartley_normalization(bad.data(), 2); }, {"point 1"});
}

TEST(Frames, UnmapInvertsMapByHand) {
  const Matrix3x3 T = {2, 0, 1, 0, 4, -2, 0, 0, 1};
  const auto p = unmap_point(T, 5, 6);  // ((5 − 1) / 2, (6 + 2) / 4)
  EXPECT_DOUBLE_EQ(p[0], 2);
  EXPECT_DOUBLE_EQ(p[1], 2);
  const auto q = map_point(T, 2, 2);
  EXPECT_DOUBLE_EQ(q[0], 5);
  EXPECT_DOUBLE_EQ(q[1], 6);
}

TEST(Frames, RejectNonAffineAndSingularFrames) {
  test::expect_error_naming([] { map_point({1, 0, 0, 0, 1, 0, 0, 1, 1}, 0, 0); }, {"affine"});
  test::expect_error_naming([] { unmap_point({0, 0, 1, 0, 1, 0, 0, 0, 1}, 0, 0); }, {"singular"});
}

TEST(FundamentalFromEssential, ByHandWithAPrincipalPoint) {
  // K1 = [[2, 0, 1], [0, 2, 3], [0, 0, 1]], K2 = I: F = E K1⁻¹ with
  // K1⁻¹ = [[.5, 0, −.5], [0, .5, −1.5], [0, 0, 1]] gives [[0, −.5, 1.5], [.5, 0, −.5], 0],
  // Frobenius norm √3.
  const Matrix3x3 K1 = {2, 0, 1, 0, 2, 3, 0, 0, 1}, I = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const Matrix3x3 F = fundamental_from_essential(kForwardMotionE, K1, I);
  expect_matrix_near(F, scaled({0, -0.5, 1.5, 0.5, 0, -0.5, 0, 0, 0}, 1 / std::sqrt(3.0)), 1e-15);
  // And back: K2ᵀ F K1 = E (unit norm: E / √2).
  expect_matrix_near(essential_from_fundamental(F, K1, I),
                     scaled(kForwardMotionE, 1 / std::sqrt(2.0)), 1e-15);
}

TEST(FundamentalFromEssential, ByHandWithTheSecondImagesIntrinsics) {
  // K1 = I, K2 = diag(2, 4, 1): F = K2⁻ᵀ E = diag(.5, .25, 1) E = [[0, −.5, 0], [.25, 0, 0], 0].
  const Matrix3x3 K2 = {2, 0, 0, 0, 4, 0, 0, 0, 1}, I = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double norm = std::sqrt(0.25 + 0.0625);
  expect_matrix_near(fundamental_from_essential(kForwardMotionE, I, K2),
                     scaled({0, -0.5, 0, 0.25, 0, 0, 0, 0, 0}, 1 / norm), 1e-15);
}

TEST(NormalizeFundamental, ByHandThroughHartleyFrames) {
  // T1 = [[2, 0, −1], [0, 2, −1], 0 0 1], T2 = I: F_n = F T1⁻¹ with
  // T1⁻¹ = [[.5, 0, .5], [0, .5, .5], 0 0 1] gives [[0, −.5, −.5], [.5, 0, .5], 0] (unit norm).
  const Matrix3x3 T1 = {2, 0, -1, 0, 2, -1, 0, 0, 1}, I = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const Matrix3x3 F_n = normalize_fundamental(kForwardMotionE, T1, I);
  expect_matrix_near(F_n, {0, -0.5, -0.5, 0.5, 0, 0.5, 0, 0, 0}, 1e-15);
  // De-normalised: F_n T1 = E (unit norm).
  expect_matrix_near(denormalize_fundamental(F_n, T1, I),
                     scaled(kForwardMotionE, 1 / std::sqrt(2.0)), 1e-15);
}

TEST(NormalizeFundamental, ByHandThroughTheSecondImagesFrame) {
  // T2 = [[2, 0, 0], [0, 1, 3], 0 0 1]: T2⁻ᵀ = [[.5, 0, 0], [0, 1, 0], [0, −3, 1]], so
  // F_n = T2⁻ᵀ E = [[0, −.5, 0], [1, 0, 0], [−3, 0, 0]], norm √(10.25).
  const Matrix3x3 T2 = {2, 0, 0, 0, 1, 3, 0, 0, 1}, I = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  expect_matrix_near(normalize_fundamental(kForwardMotionE, I, T2),
                     scaled({0, -0.5, 0, 1, 0, 0, -3, 0, 0}, 1 / std::sqrt(10.25)), 1e-15);
}

TEST(Conversions, ZeroStaysZero) {
  // The eight-point step's answer for a sample without a solution (e = 0) must stay 0.
  const Matrix3x3 zero{}, K = {800, 0, 300, 0, 800, 200, 0, 0, 1};
  const PairFrames frames{K, K, {0.01, 0, -3, 0, 0.01, -2, 0, 0, 1}, K};
  expect_matrix_near(essential_from_network_fundamental(zero, frames), zero, 0);
}

// A calibrated pair seen through random intrinsics and the Hartley frames of its pixel points.
struct FramedPair {
  test::SyntheticPair pair;
  Matrix3x3 E{};
  PairFrames frames;
  std::vector<double> hartley;  // n×4 in the Hartley frames
};

FramedPair framed_pair(std::uint32_t seed) {
  FramedPair f;
  f.pair = test::synthetic_pair(40, seed, 0.0);
  essential_from_pose(f.pair.R.data(), f.pair.t.data(), f.E.data());
  f.frames.K1 = intrinsics_matrix(800 + seed, 760, 330, 250);
  f.frames.K2 = intrinsics_matrix(650, 700 + seed, 300, 210);
  std::vector<double> pixels1, pixels2;
  for (std::size_t i = 0; i < 40; ++i) {
    const auto a = map_point(f.frames.K1, f.pair.xs[4 * i], f.pair.xs[4 * i + 1]);
    const auto b = map_point(f.frames.K2, f.pair.xs[4 * i + 2], f.pair.xs[4 * i + 3]);
    pixels1.insert(pixels1.end(), a.begin(), a.end());
    pixels2.insert(pixels2.end(), b.begin(), b.end());
  }
  f.frames.T1 = hartley_normalization(pixels1.data(), 40);
  f.frames.T2 = hartley_normalization(pixels2.data(), 40);
  for (std::size_t i = 0; i < 40; ++i) {
    const auto a = map_point(f.frames.T1, pixels1[2 * i], pixels1[2 * i + 1]);
    const auto b = map_point(f.frames.T2, pixels2[2 * i], pixels2[2 * i + 1]);
    f.hartley.insert(f.hartley.end(), {a[0], a[1], b[0], b[1]});
  }
  return f;
}

TEST(Conversions, NetworkFrameRoundTripGivesTheSameE) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const FramedPair f = framed_pair(seed);
    const Matrix3x3 F_n = network_fundamental_from_essential(f.E, f.frames);
    expect_matrix_near(essential_from_network_fundamental(F_n, f.frames), f.E, 1e-12);
  }
}

TEST(Conversions, EveryFrameKeepsTheEpipolarConstraint) {
  const FramedPair f = framed_pair(7);
  const Matrix3x3 F_n = network_fundamental_from_essential(f.E, f.frames);
  const Matrix3x3 F_pix = denormalize_fundamental(F_n, f.frames.T1, f.frames.T2);
  // Exact correspondences: episym ≈ 0 in the Hartley frames under F_n …
  std::vector<double> d(40);
  episym(f.hartley.data(), F_n.data(), 40, d.data(), 0.0);
  for (double v : d) EXPECT_LT(v, 1e-20);
  // … and in pixels under F_pix, and the Hartley points taken back give the calibrated ones.
  for (std::size_t i = 0; i < 40; ++i) {
    const auto p1 = unmap_point(f.frames.T1, f.hartley[4 * i], f.hartley[4 * i + 1]);
    const auto p2 = unmap_point(f.frames.T2, f.hartley[4 * i + 2], f.hartley[4 * i + 3]);
    const double r0 = F_pix[0] * p1[0] + F_pix[1] * p1[1] + F_pix[2];
    const double r1 = F_pix[3] * p1[0] + F_pix[4] * p1[1] + F_pix[5];
    const double r2 = F_pix[6] * p1[0] + F_pix[7] * p1[1] + F_pix[8];
    EXPECT_NEAR(p2[0] * r0 + p2[1] * r1 + r2, 0, 1e-12);
    const auto c1 = unmap_point(f.frames.K1, p1[0], p1[1]);
    EXPECT_NEAR(c1[0], f.pair.xs[4 * i], 1e-12);
    EXPECT_NEAR(c1[1], f.pair.xs[4 * i + 1], 1e-12);
  }
}

TEST(EssentialEstimates, AreTheOutputInEssentialModeAndItsEPerSampleInFundamentalMode) {
  const FramedPair a = framed_pair(11), b = framed_pair(12);
  const Matrix3x3 Fa = network_fundamental_from_essential(a.E, a.frames);
  const Matrix3x3 Fb = network_fundamental_from_essential(b.E, b.frames);
  std::vector<double> e_hat(Fa.begin(), Fa.end());
  e_hat.insert(e_hat.end(), Fb.begin(), Fb.end());
  EXPECT_EQ(essential_estimates(e_hat.data(), 2, {}), e_hat);
  const std::vector<double> e = essential_estimates(e_hat.data(), 2, {a.frames, b.frames});
  ASSERT_EQ(e.size(), 18u);
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(e[k], a.E[k], 1e-12);
    EXPECT_NEAR(e[9 + k], b.E[k], 1e-12);
  }
  test::expect_error_naming([&] { essential_estimates(e_hat.data(), 2, {a.frames}); },
                            {"1 fundamental-mode frames for 2 pairs"});
}

}  // namespace
}  // namespace oanet
