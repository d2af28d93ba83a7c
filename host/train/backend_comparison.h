// `--compare-cpu`: one training step run by two backends from the same weights, batch and
// optimizer state, and how far apart they land. Every error is a relative one:
//   losses     max over stages and terms (classif, geo, total) of |a − b| / |b|
// Stages are compared up to the first whose eight-point step has a sample with fewer than 8
// positive weights (common early in training): that sample's E is any unit vector of a null
// space, so its geometry term and every later stage (whose input holds its epipolar residual)
// are not functions two backends can agree on; the rest of that stage is compared.
//   logits     training-mode logits of every stage, max|a − b| / max|b| per stage
//   gradients  per tensor max|a − b| / max(max|b|, 1e-3 · max over the model |b|), the rule of
//              the parity fixtures: a tensor whose exact gradient is ~0 (a conv bias that feeds
//              an InstanceNorm) is measured against the model's gradient scale, not its own noise.
//              The maximum is reported; the median over tensors is held to the tolerance (the
//              fixtures hold both): one eight-point problem whose eigenvalue gap is barely above
//              the degenerate threshold multiplies float32 rounding in XwX by 1/(λ1 − λ0) in the
//              gradients of the few tensors it reaches, which says nothing about the backend
//   weights    after the Adam update, max|a − b| / max|b| over the whole parameter arena, and the
//              same over the BatchNorm running statistics. Over the arena, not per tensor,
//              because Adam divides each element by its own gradient magnitude: an element whose
//              gradient is at float32 noise level steps ±lr with an undetermined sign, so a
//              per-tensor measure on a tensor that starts at 0 (a BatchNorm β) would read 200%
//              where the weights differ by 2·lr absolute. Likewise a BatchNorm that follows an
//              InstanceNorm sees a batch mean that is exactly 0 in exact arithmetic, so its
//              running_mean holds only rounding noise (~1e-9) that no backend reproduces.
#pragma once
#include <cstdint>
#include <string>

#include "base/error.h"
#include "host/core/model_api.h"

namespace oanet {

struct ComparisonResult {
  std::int64_t step = 0;
  double losses = 0;
  double logits = 0;
  double gradients = 0;         // maximum over tensors
  double gradients_median = 0;  // median over tensors
  double weights = 0;
  std::string worst_gradient;  // the tensor with the largest gradient error
  std::string worst_weight;    // the tensor with the largest weight (or running-stat) difference
  bool skipped = false;        // both backends' NaN guards skipped the step (weights compared only)
  int stages = 0;              // of the model
  int compared_stages = 0;     // stages 0 … compared_stages−1 were compared
  // What the tolerance applies to: losses, logits, the gradient median and the weights.
  double checked_error() const;
};

// Thrown when checked_error() exceeds the tolerance or the backends disagree on skipping.
class ComparisonFailure : public Error {
 public:
  using Error::Error;
};

// Runs the step on |primary| (whose state the step really advances) and on |reference| (set to
// |primary|'s weights and Adam state first), both from |batch| at |step|. Training-mode logits
// come from a forward of each backend whose effect on the running statistics is undone, so the
// trajectory of |primary| is the same as without the comparison. |primary_report| receives the
// primary's StepReport. Throws ComparisonFailure when one backend skipped the step and the other
// did not. A null |reference| runs only the primary's part and returns an empty result: a
// data-parallel rank other than 0, whose collectives must follow rank 0's in the same order.
ComparisonResult compare_training_step(ModelBackend& primary, ModelBackend* reference,
                                       const Batch& batch, std::int64_t step,
                                       const LossConfig& loss, const AdamConfig& adam,
                                       StepReport& primary_report);

// One line for the console and the failure message.
std::string describe_comparison(const ComparisonResult& result, const std::string& primary,
                                const std::string& reference);

}  // namespace oanet
