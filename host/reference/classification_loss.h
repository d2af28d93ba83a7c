// The balanced classification loss of OANet (oanet-implementation.md §3.3) and precision/recall
// (§4.4), on the logits of one stage. Derivation: docs/derivations/losses.md.
//
// Per point, with label c = +1 if ys < obj_geod_th, −1 if ys ≥ obj_geod_th (a NaN ys is neither,
// as in the published masks, and contributes nothing) and z = c · logit,
//   ℓ(z) = −log(σ(z) + ε),  ε = 2.220446049250313e-16 (np.finfo(float).eps, as published),
// evaluated as −logaddexp(log σ(z), log ε), which is the published function itself (so it keeps
// the published cap ℓ ≤ −log ε ≈ 36.04 and its vanishing gradient far below it) but never
// rounds σ(z) to 0 or 1. Per sample 0.5·Σ_pos ℓ/n_pos + 0.5·Σ_neg ℓ/n_neg with n = max(count, 1);
// the loss is the mean over the batch.
#pragma once
#include <cstdint>
#include <type_traits>

namespace oanet {

inline constexpr double kClassificationEpsilon = 2.220446049250313e-16;

// ℓ(z) = −log(σ(z) + ε) and dℓ/dz = −σ(z)σ(−z)/(σ(z) + ε), both finite for every finite z.
double neg_log_sigmoid_eps(double z, double eps = kClassificationEpsilon);
double neg_log_sigmoid_eps_derivative(double z, double eps = kClassificationEpsilon);

// |logits|, |ys|: B×N. Returns the balanced loss (not multiplied by loss_classif). If |d_logits|
// is non-null, writes dL/dlogits (B×N, overwrite; not deduced, so nullptr works).
template <class T>
T classification_loss(const T* logits, const T* ys, std::int64_t batch, std::int64_t points,
                      double obj_geod_th, std::type_identity_t<T>* d_logits);

struct PrecisionRecall {
  double precision = 0;  // mean over the batch of TP / predicted
  double recall = 0;     // mean over the batch of TP / true inliers
};

// Predicted inlier: logit > 0; true inlier: ys < obj_geod_th. A sample whose denominator is zero
// (no predicted inlier, or no true inlier) contributes 0 to that mean where the published code
// gives NaN; it still counts in the batch size. |logits|, |ys|: B×N.
template <class T>
PrecisionRecall precision_recall(const T* logits, const T* ys, std::int64_t batch,
                                 std::int64_t points, double obj_geod_th);

}  // namespace oanet
