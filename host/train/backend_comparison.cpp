#include "host/train/backend_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "host/core/parameters.h"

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

// The geometry term (and the total that includes it) only when no eight-point problem of the
// step was degenerate: a degenerate sample's E is any unit vector of a null space (eight_point.h),
// so its geometry loss is not a function of the inputs that two backends could agree on.
double loss_error(const StepReport& a, const StepReport& b) {
  const bool geometry_defined = a.degenerate_samples == 0 && b.degenerate_samples == 0;
  double e = 0;
  if (geometry_defined)
    e = relative(std::abs(a.loss_total - b.loss_total), std::abs(b.loss_total));
  for (std::size_t s = 0; s < a.stages.size() && s < b.stages.size(); ++s) {
    e = worst(e, relative(std::abs(a.stages[s].classif - b.stages[s].classif),
                          std::abs(b.stages[s].classif)));
    if (geometry_defined)
      e = worst(e, relative(std::abs(a.stages[s].geo - b.stages[s].geo),
                            std::abs(b.stages[s].geo)));
  }
  return e;
}

double logit_error(const ForwardResult& a, const ForwardResult& b) {
  OANET_CHECK(a.stages.size() == b.stages.size(), "the backends returned ", a.stages.size(),
              " and ", b.stages.size(), " stages");
  double e = 0;
  for (std::size_t s = 0; s < a.stages.size(); ++s) {
    const auto& la = a.stages[s].logits;
    const auto& lb = b.stages[s].logits;
    OANET_CHECK(la.size() == lb.size(), "stage ", s, " logits differ in size");
    e = worst(e, relative(max_abs_diff(la.data(), lb.data(), la.size()),
                          max_abs(lb.data(), lb.size())));
  }
  return e;
}

// Per-tensor errors; the maximum (and its tensor) and the median over tensors.
struct GradientErrors {
  double max = 0, median = 0;
  std::string worst_name;
};

GradientErrors gradient_error(const TensorTable& table, const std::vector<float>& a,
                              const std::vector<float>& b) {
  const double floor = kNullGradientFraction * max_abs(b.data(), b.size());
  GradientErrors g;
  std::vector<double> per_tensor;
  for (const TensorSpec& spec : table.specs()) {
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

// max over the tensors of one arena of max|a − b| / max|b over the arena|; |worst_name| is set to
// the tensor holding the largest difference when it beats |e|.
double arena_error(const TensorTable& table, const std::vector<float>& a,
                   const std::vector<float>& b, double e, std::string& worst_name) {
  const double scale = max_abs(b.data(), b.size());
  for (const TensorSpec& spec : table.specs()) {
    const double t =
        relative(max_abs_diff(a.data() + spec.offset, b.data() + spec.offset, spec.size), scale);
    if (!(t <= e)) worst_name = spec.name;
    e = worst(e, t);
  }
  return e;
}

double weight_error(const ModelTables& tables, const ModelState<float>& a,
                    const ModelState<float>& b, std::string& worst_name) {
  const double e = arena_error(tables.parameters, a.parameters, b.parameters, 0, worst_name);
  return arena_error(tables.buffers, a.buffers, b.buffers, e, worst_name);
}

}  // namespace

double ComparisonResult::checked_error() const {
  return worst(worst(losses, logits), worst(gradients_median, weights));
}

ComparisonResult compare_training_step(ModelBackend& primary, ModelBackend& reference,
                                       const Batch& batch, std::int64_t step,
                                       const LossConfig& loss, const AdamConfig& adam,
                                       StepReport& primary_report) {
  const ModelState<float> start = primary.state();
  const AdamState adam_start = primary.adam_state();
  reference.set_state(start);
  reference.set_adam_state(adam_start);

  // Training-mode logits; the forward updates running statistics, so both are reset afterwards.
  const ForwardResult forward_primary = primary.forward(batch, /*training=*/true);
  const ForwardResult forward_reference = reference.forward(batch, /*training=*/true);
  primary.set_state(start);
  reference.set_state(start);

  primary_report = primary.train_step(batch, step, loss, adam);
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
  if (!result.skipped) {
    result.losses = loss_error(primary_report, reference_report);
    result.logits = logit_error(forward_primary, forward_reference);
    const GradientErrors g =
        gradient_error(tables.parameters, primary.gradients(), reference.gradients());
    result.gradients = g.max;
    result.gradients_median = g.median;
    result.worst_gradient = g.worst_name;
  }
  result.weights =
      weight_error(tables, primary.state(), reference.state(), result.worst_weight);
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
  return line;
}

}  // namespace oanet

