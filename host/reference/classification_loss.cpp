// Balanced classification loss and precision/recall. Everything is accumulated in double.
#include "host/reference/classification_loss.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"

namespace oanet {
namespace {

// log σ(z) = −softplus(−z), exact for every finite z.
double log_sigmoid(double z) { return std::min(z, 0.0) - std::log1p(std::exp(-std::abs(z))); }

double sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

// +1 inlier, −1 outlier, 0 for a NaN distance, which the published is_pos/is_neg masks both
// exclude (it then counts in neither n_pos nor n_neg and has no loss or gradient).
template <class T>
double label(T ys, double obj_geod_th) {
  if (ys < obj_geod_th) return 1.0;
  return ys >= obj_geod_th ? -1.0 : 0.0;
}

void check_sizes(const char* what, std::int64_t batch, std::int64_t points) {
  OANET_CHECK(batch > 0 && points > 0, what, ": batch (", batch, ") and points (", points,
              ") must be positive");
}

}  // namespace

double neg_log_sigmoid_eps(double z, double eps) {
  // −log(σ + ε) = −logaddexp(log σ, log ε).
  const double a = log_sigmoid(z), b = std::log(eps);
  return -(std::max(a, b) + std::log1p(std::exp(-std::abs(a - b))));
}

double neg_log_sigmoid_eps_derivative(double z, double eps) {
  // σ'(z) = σ(z)σ(−z); σ/(σ + ε) = sigmoid(log σ − log ε) keeps the ratio exact when σ ≪ ε.
  return -sigmoid(-z) * sigmoid(log_sigmoid(z) - std::log(eps));
}

template <class T>
T classification_loss(const T* logits, const T* ys, std::int64_t batch, std::int64_t points,
                      double obj_geod_th, std::type_identity_t<T>* d_logits) {
  check_sizes("classification_loss", batch, points);
  double total = 0;
  for (std::int64_t b = 0; b < batch; ++b) {
    const T* logit_b = logits + b * points;  // N
    const T* ys_b = ys + b * points;         // N
    std::int64_t n_pos = 0, n_neg = 0;
    for (std::int64_t i = 0; i < points; ++i) {
      n_pos += ys_b[i] < obj_geod_th ? 1 : 0;
      n_neg += ys_b[i] >= obj_geod_th ? 1 : 0;
    }
    const double weight_pos = 0.5 / static_cast<double>(std::max<std::int64_t>(n_pos, 1));
    const double weight_neg = 0.5 / static_cast<double>(std::max<std::int64_t>(n_neg, 1));
    for (std::int64_t i = 0; i < points; ++i) {
      const double c = label(ys_b[i], obj_geod_th);
      const double weight = c > 0 ? weight_pos : c < 0 ? weight_neg : 0.0;
      double d_logit = 0.0;
      if (weight != 0.0) {
        const double z = c * static_cast<double>(logit_b[i]);
        total += weight * neg_log_sigmoid_eps(z);
        d_logit = c * weight * neg_log_sigmoid_eps_derivative(z) / static_cast<double>(batch);
      }
      if (d_logits) d_logits[b * points + i] = static_cast<T>(d_logit);
    }
  }
  return static_cast<T>(total / static_cast<double>(batch));
}

template <class T>
PrecisionRecall precision_recall(const T* logits, const T* ys, std::int64_t batch,
                                 std::int64_t points, double obj_geod_th) {
  check_sizes("precision_recall", batch, points);
  PrecisionRecall result;
  for (std::int64_t b = 0; b < batch; ++b) {
    std::int64_t true_positive = 0, predicted = 0, actual = 0;
    for (std::int64_t i = 0; i < points; ++i) {
      const bool pred = logits[b * points + i] > T(0);
      const bool gt = ys[b * points + i] < obj_geod_th;
      true_positive += pred && gt ? 1 : 0;
      predicted += pred ? 1 : 0;
      actual += gt ? 1 : 0;
    }
    if (predicted > 0) result.precision += double(true_positive) / double(predicted);
    if (actual > 0) result.recall += double(true_positive) / double(actual);
  }
  result.precision /= static_cast<double>(batch);
  result.recall /= static_cast<double>(batch);
  return result;
}

#define OANET_INSTANTIATE_CLASSIFICATION_LOSS(T)                                               \
  template T classification_loss<T>(const T*, const T*, std::int64_t, std::int64_t, double, T*); \
  template PrecisionRecall precision_recall<T>(const T*, const T*, std::int64_t, std::int64_t,   \
                                               double);
OANET_INSTANTIATE_CLASSIFICATION_LOSS(float)
OANET_INSTANTIATE_CLASSIFICATION_LOSS(double)
#undef OANET_INSTANTIATE_CLASSIFICATION_LOSS

}  // namespace oanet
