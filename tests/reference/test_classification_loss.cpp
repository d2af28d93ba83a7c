// The balanced classification loss: agreement with the published −log(σ(c·z) + ε), the balancing,
// its gradient against central differences, and precision/recall.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "host/reference/classification_loss.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

// The published per-point loss, literally, in double.
double published_loss(double z) {
  return -std::log(1.0 / (1.0 + std::exp(-z)) + kClassificationEpsilon);
}

TEST(ClassificationLoss, AgreesWithPublishedFormWhereverItIsFinite) {
  for (double z = -30.0; z <= 30.0; z += 0.0625) {
    const double expected = published_loss(z);
    // The literal form rounds σ(z) near 1 to an absolute 1e-16; relative 1e-13 elsewhere.
    EXPECT_NEAR(neg_log_sigmoid_eps(z), expected, 1e-15 + 1e-13 * expected) << "z " << z;
  }
  // Far below, the published cap −log ε ≈ 36.04 holds; far above, −log(1 + ε) = −ε (the published
  // function is slightly negative there, and so is ours). Both stay finite.
  EXPECT_NEAR(neg_log_sigmoid_eps(-1000.0), -std::log(kClassificationEpsilon), 1e-13);
  EXPECT_NEAR(neg_log_sigmoid_eps(-60.0), published_loss(-60.0), 1e-12);
  EXPECT_NEAR(neg_log_sigmoid_eps(1000.0), -kClassificationEpsilon, 1e-30);
  EXPECT_TRUE(std::isfinite(neg_log_sigmoid_eps_derivative(-1000.0)));
  EXPECT_TRUE(std::isfinite(neg_log_sigmoid_eps_derivative(1000.0)));
}

TEST(ClassificationLoss, AgreesWithPublishedFloat32Form) {
  // What the published code computes in float32: σ in float, then + ε (representable in float).
  for (float z = -30.0f; z <= 30.0f; z += 0.25f) {
    const float sigmoid = 1.0f / (1.0f + std::exp(-z));
    const float expected = -std::log(sigmoid + static_cast<float>(kClassificationEpsilon));
    // float32 rounding of σ: absolute ~6e-8, relative ~1e-6 of ℓ where σ is small.
    EXPECT_NEAR(neg_log_sigmoid_eps(z), expected, 1e-7 + 1e-6 * expected) << "z " << z;
  }
}

TEST(ClassificationLoss, DerivativeMatchesFiniteDifferences) {
  for (double z : {-50.0, -36.0, -20.0, -3.0, -0.5, 0.0, 0.7, 4.0, 25.0}) {
    const double step = 1e-5;
    const double numeric =
        (neg_log_sigmoid_eps(z + step) - neg_log_sigmoid_eps(z - step)) / (2 * step);
    // Step 1e-5: truncation ~1e-11, rounding ~1e-11 (ℓ ≤ 36): absolute 1e-9.
    EXPECT_NEAR(neg_log_sigmoid_eps_derivative(z), numeric, 1e-9) << "z " << z;
  }
}

TEST(ClassificationLoss, BalancesPositivesAndNegativesPerSample) {
  // Sample 0: 1 positive, 3 negatives. Sample 1: no positive (n_pos clamps to 1).
  const std::vector<double> logits = {2.0, -1.0, 0.5, -3.0, 0.3, -0.2, 1.0, 0.0};
  const std::vector<double> ys = {1e-5, 1e-3, 2e-4, 1e-2, 1.0, 1.0, 1.0, 1.0};
  const auto l = [](double z) { return neg_log_sigmoid_eps(z); };
  const double sample0 = 0.5 * l(2.0) + 0.5 * (l(1.0) + l(-0.5) + l(3.0)) / 3;
  const double sample1 = 0.5 * (l(-0.3) + l(0.2) + l(-1.0) + l(0.0)) / 4;
  EXPECT_NEAR(classification_loss(logits.data(), ys.data(), 2, 4, 1e-4, nullptr),
              (sample0 + sample1) / 2, 1e-15);
}

TEST(ClassificationLoss, NanDistanceIsNeitherPositiveNorNegative) {
  // The published masks ys < th and ys ≥ th are both false for NaN: no loss, no gradient, and
  // the point does not count in n_neg.
  const std::vector<double> logits = {1.0, -1.0, 0.5};
  const std::vector<double> ys = {0.0, 1.0, std::numeric_limits<double>::quiet_NaN()};
  std::vector<double> d_logits(3);
  const double loss = classification_loss(logits.data(), ys.data(), 1, 3, 1e-4, d_logits.data());
  EXPECT_NEAR(loss, 0.5 * neg_log_sigmoid_eps(1.0) + 0.5 * neg_log_sigmoid_eps(1.0), 1e-15);
  EXPECT_EQ(d_logits[2], 0.0);
}

TEST(ClassificationLoss, GradientMatchesFiniteDifferences) {
  const std::int64_t batch = 3, points = 40;
  const std::vector<double> logits = test::random_vector<double>(batch * points, 1, -8.0, 8.0);
  std::vector<double> ys = test::random_vector<double>(batch * points, 2, 0.0, 3e-4);
  std::vector<double> analytic(batch * points), numeric(batch * points);
  classification_loss(logits.data(), ys.data(), batch, points, 1e-4, analytic.data());
  const double step = 1e-5;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    std::vector<double> plus = logits, minus = logits;
    plus[i] += step;
    minus[i] -= step;
    numeric[i] = (classification_loss(plus.data(), ys.data(), batch, points, 1e-4, nullptr) -
                  classification_loss(minus.data(), ys.data(), batch, points, 1e-4, nullptr)) /
                 (2 * step);
  }
  // Smooth in the logits; step 1e-5: truncation ~1e-11, rounding ~1e-11 of a gradient ~1e-2.
  EXPECT_LT(test::relative_error(analytic, numeric), 1e-7);
}

TEST(ClassificationLoss, FloatAgreesWithDouble) {
  const std::vector<double> logits = test::random_vector<double>(200, 3, -10.0, 10.0);
  const std::vector<double> ys = test::random_vector<double>(200, 4, 0.0, 3e-4);
  const std::vector<float> logits_f(logits.begin(), logits.end()), ys_f(ys.begin(), ys.end());
  const std::vector<double> logits_rounded(logits_f.begin(), logits_f.end());
  const std::vector<double> ys_rounded(ys_f.begin(), ys_f.end());
  const double exact =
      classification_loss(logits_rounded.data(), ys_rounded.data(), 2, 100, 1e-4, nullptr);
  // Accumulated in double inside: only the final rounding to float separates them.
  EXPECT_NEAR(classification_loss(logits_f.data(), ys_f.data(), 2, 100, 1e-4, nullptr), exact,
              1e-7 * exact);
}

TEST(PrecisionRecall, CountsPerSampleAndDefinesEmptyDenominators) {
  // Sample 0: predicted {0, 1, 2}, true {0, 3}: P = 1/3, R = 1/2.
  // Sample 1: nothing predicted, nothing true: both denominators zero, contributes 0 to each.
  const std::vector<double> logits = {1.0, 0.5, 2.0, -1.0, 0.0, -1.0, -2.0, -0.1};
  const std::vector<double> ys = {0.0, 1.0, 1.0, 5e-5, 1.0, 1.0, 1.0, 1.0};
  const PrecisionRecall pr = precision_recall(logits.data(), ys.data(), 2, 4, 1e-4);
  EXPECT_NEAR(pr.precision, (1.0 / 3 + 0.0) / 2, 1e-15);
  EXPECT_NEAR(pr.recall, (0.5 + 0.0) / 2, 1e-15);
}

}  // namespace
}  // namespace oanet
