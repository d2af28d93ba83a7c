#include "host/train/backend_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "host/core/parameters.h"
#include "host/geometry/eight_point.h"

namespace oanet {
namespace {

constexpr double kNullGradientFraction = 1e-3;  // the parity fixtures' rule for ~0 gradients

// NaN anywhere makes the comparison fail instead of passing silently.
double worst(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::numeric_limits<double>::infinity();
  return std::max(a, b);
}

template <class A, class B>
double max_abs_diff(const A* a, const B* b, std::size_t n) {
  double d = 0;
  for (std::size_t i = 0; i < n; ++i)
    d = worst(d, std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i])));
  return d;
}

template <class T>
double max_abs(const T* a, std::size_t n) {
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) m = worst(m, std::abs(static_cast<double>(a[i])));
  return m;
}

double relative(double diff, double scale) {
  if (diff == 0) return 0;
  return scale > 0 ? diff / scale : std::numeric_limits<double>::infinity();
}

// The first stage whose eight-point step has a sample with fewer than 8 positive weights
// (w = relu(tanh(logit)) > 0 ⇔ logit > 0) in |forward|, or the stage count. Such a sample's E is
// any unit vector of a null space, so its geometry loss, and every later stage (whose input holds
// the epipolar residual of that E), is not a function two backends can agree on.
int first_undefined_stage(const ForwardResult& forward, std::int64_t batch,
                          std::int64_t points) {
  for (std::size_t s = 0; s < forward.stages.size(); ++s) {
    const std::vector<double>& logits = forward.stages[s].logits;  // B×N
    for (std::int64_t b = 0; b < batch; ++b) {
      std::int64_t positive = 0;
      for (std::int64_t i = 0; i < points; ++i) positive += logits[b * points + i] > 0;
      if (positive < kEightPointMinWeights) return static_cast<int>(s);
    }
  }
  return static_cast<int>(forward.stages.size());
}

// Classification terms of the stages ≤ |last|, geometry terms of the stages < |defined|, and the
// total when every stage is defined.
double loss_error(const StepReport& a, const StepReport& b, int last, int defined) {
  double e = 0;
  if (defined == static_cast<int>(a.stages.size()))
    e = relative(std::abs(a.loss_total - b.loss_total), std::abs(b.loss_total));
  for (int s = 0; s <= last; ++s) {
    e = worst(e, relative(std::abs(a.stages[s].classif - b.stages[s].classif),
                          std::abs(b.stages[s].classif)));
    if (s < defined)
      e = worst(e, relative(std::abs(a.stages[s].geo - b.stages[s].geo),
                            std::abs(b.stages[s].geo)));
  }
  return e;
}

double logit_error(const ForwardResult& a, const ForwardResult& b, int last) {
  OANET_CHECK(a.stages.size() == b.stages.size(), "the backends returned ", a.stages.size(),
              " and ", b.stages.size(), " stages");
  double e = 0;
  for (int s = 0; s <= last; ++s) {
    const auto& la = a.stages[s].logits;
    const auto& lb = b.stages[s].logits;
    OANET_CHECK(la.size() == lb.size(), "stage ", s, " logits differ in size");
    e = worst(e, relative(max_abs_diff(la.data(), lb.data(), la.size()),
                          max_abs(lb.data(), lb.size())));
  }
  return e;
}

// Per-tensor errors over the tensors of stages ≤ |last|; the maximum (and its tensor) and the
// median over those tensors.
struct GradientErrors {
  double max = 0, median = 0;
  std::string worst_name;
};

GradientErrors gradient_error(const TensorTable& table, const std::vector<float>& a,
                              const std::vector<float>& b, int last) {
  const double floor = kNullGradientFraction * max_abs(b.data(), b.size());
  GradientErrors g;
  std::vector<double> per_tensor;
  for (const TensorSpec& spec : table.specs()) {
    if (spec.stage > last) continue;
    const double scale = std::max(max_abs(b.data() + spec.offset, spec.size), floor);
    const double t =
        relative(max_abs_diff(a.data() + spec.offset, b.data() + spec.offset, spec.size), scale);
    if (!(t <= g.max)) g.worst_name = spec.name;
    g.max = worst(g.max, t);
    per_tensor.push_back(std::isnan(t) ? std::numeric_limits<double>::infinity() : t);
  }
  if (!per_tensor.empty()) {
    std::nth_element(per_tensor.begin(), per_tensor.begin() + per_tensor.size() / 2,
                     per_tensor.end());
    g.median = per_tensor[per_tensor.size() / 2];
  }
  return g;
}

// max over the tensors of stages ≤ |last| of max|a − b| / max|b over the arena|; |worst_name| is
// set to the tensor holding the largest difference when it beats |e|.
double arena_error(const TensorTable& table, const std::vector<float>& a,
                   const std::vector<float>& b, int last, double e, std::string& worst_name) {
  const double scale = max_abs(b.data(), b.size());
  for (const TensorSpec& spec : table.specs()) {
    if (spec.stage > last) continue;
    const double t =
        relative(max_abs_diff(a.data() + spec.offset, b.data() + spec.offset, spec.size), scale);
    if (!(t <= e)) worst_name = spec.name;
    e = worst(e, t);
  }
  return e;
}

double weight_error(const ModelTables& tables, const ModelState<float>& a,
                    const ModelState<float>& b, int last, std::string& worst_name) {
  const double e =
      arena_error(tables.parameters, a.parameters, b.parameters, last, 0, worst_name);
  return arena_error(tables.buffers, a.buffers, b.buffers, last, e, worst_name);
}

}  // namespace

double ComparisonResult::checked_error() const {
  return worst(worst(losses, logits), worst(gradients_median, weights));
}

ComparisonResult compare_training_step(ModelBackend& primary, ModelBackend* reference_backend,
                                       const Batch& batch, std::int64_t step,
                                       const LossConfig& loss, const AdamConfig& adam,
                                       StepReport& primary_report) {
  const ModelState<float> start = primary.state();
  const AdamState adam_start = primary.adam_state();
  // Training-mode logits; the forward updates running statistics, so the state is reset after.
  const ForwardResult forward_primary = primary.forward(batch, /*training=*/true);
  primary.set_state(start);
  primary_report = primary.train_step(batch, step, loss, adam);
  if (!reference_backend) return {};

  ModelBackend& reference = *reference_backend;
  reference.set_state(start);
  reference.set_adam_state(adam_start);
  const ForwardResult forward_reference = reference.forward(batch, /*training=*/true);
  reference.set_state(start);
  const StepReport reference_report = reference.train_step(batch, step, loss, adam);
  if (primary_report.skipped != reference_report.skipped)
    throw ComparisonFailure(detail::concat(
        "--compare-cpu at step ", step, ": ", primary.name(),
        primary_report.skipped ? " skipped" : " applied", " the update but ", reference.name(),
        reference_report.skipped ? " skipped" : " applied", " it (NaN guards disagree)"));

  const ModelTables tables = build_model_tables(primary.config());
  ComparisonResult result;
  result.step = step;
  result.skipped = primary_report.skipped;
  result.stages = static_cast<int>(forward_reference.stages.size());
  const int defined = first_undefined_stage(forward_reference, batch.batch, batch.points);
  // Stage |defined| still sees defined inputs; only its geometry term and the stages after it
  // depend on an arbitrary E.
  const int last = std::min(defined, result.stages - 1);
  result.compared_stages = last + 1;
  if (!result.skipped) {
    result.losses = loss_error(primary_report, reference_report, last, defined);
    result.logits = logit_error(forward_primary, forward_reference, last);
    const GradientErrors g =
        gradient_error(tables.parameters, primary.gradients(), reference.gradients(), last);
    result.gradients = g.max;
    result.gradients_median = g.median;
    result.worst_gradient = g.worst_name;
  }
  result.weights =
      weight_error(tables, primary.state(), reference.state(), last, result.worst_weight);
  return result;
}

std::string describe_comparison(const ComparisonResult& r, const std::string& primary,
                                const std::string& reference) {
  auto named = [](const std::string& tensor) { return tensor.empty() ? "" : " (" + tensor + ")"; };
  char line[640];
  std::snprintf(line, sizeof line,
                "compare %s vs %s at step %lld: max relative difference losses %.2e, logits "
                "%.2e, gradients %.2e%s (median over tensors %.2e), updated weights %.2e%s%s",
                primary.c_str(), reference.c_str(), static_cast<long long>(r.step), r.losses,
                r.logits, r.gradients, named(r.worst_gradient).c_str(), r.gradients_median,
                r.weights,
                named(r.worst_weight).c_str(),
                r.skipped ? " (step skipped by both NaN guards)" : "");
  std::string text = line;
  if (r.compared_stages < r.stages)
    text += detail::concat("; stages ", r.compared_stages, "-", r.stages - 1,
                           " not compared (they depend on the arbitrary E of a sample with < 8 "
                           "positive weights in stage ", r.compared_stages - 1, ")");
  return text;
}

}  // namespace oanet

