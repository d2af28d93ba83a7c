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

double loss_error(const StepReport& a, const StepReport& b) {
  double e = relative(std::abs(a.loss_total - b.loss_total), std::abs(b.loss_total));
  for (std::size_t s = 0; s < a.stages.size() && s < b.stages.size(); ++s) {
    e = worst(e, relative(std::abs(a.stages[s].classif - b.stages[s].classif),
                          std::abs(b.stages[s].classif)));
    e = worst(e, relative(std::abs(a.stages[s].geo - b.stages[s].geo), std::abs(b.stages[s].geo)));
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

double gradient_error(const TensorTable& table, const std::vector<float>& a,
                      const std::vector<float>& b, std::string& worst_name) {
  const double floor = kNullGradientFraction * max_abs(b.data(), b.size());
  double e = 0;
  for (const TensorSpec& spec : table.specs()) {
    const double scale = std::max(max_abs(b.data() + spec.offset, spec.size), floor);
    const double t =
        relative(max_abs_diff(a.data() + spec.offset, b.data() + spec.offset, spec.size), scale);
    if (!(t <= e)) worst_name = spec.name;
    e = worst(e, t);
  }
  return e;
}

double weight_error(const TensorTable& buffers, const ModelState<float>& a,
                    const ModelState<float>& b) {
  double e = relative(max_abs_diff(a.parameters.data(), b.parameters.data(), a.parameters.size()),
                      max_abs(b.parameters.data(), b.parameters.size()));
  for (const TensorSpec& spec : buffers.specs()) {
    e = worst(e, relative(max_abs_diff(a.buffers.data() + spec.offset,
                                       b.buffers.data() + spec.offset, spec.size),
                          max_abs(b.buffers.data() + spec.offset, spec.size)));
  }
  return e;
}

}  // namespace

double ComparisonResult::max_error() const {
  return worst(worst(losses, logits), worst(gradients, weights));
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
    result.gradients = gradient_error(tables.parameters, primary.gradients(),
                                      reference.gradients(), result.worst_gradient);
  }
  result.weights = weight_error(tables.buffers, primary.state(), reference.state());
  return result;
}

std::string describe_comparison(const ComparisonResult& r, const std::string& primary,
                                const std::string& reference) {
  char line[512];
  std::snprintf(line, sizeof line,
                "compare %s vs %s at step %lld: max relative difference losses %.2e, logits "
                "%.2e, gradients %.2e%s%s%s, updated weights %.2e%s",
                primary.c_str(), reference.c_str(), static_cast<long long>(r.step), r.losses,
                r.logits, r.gradients, r.worst_gradient.empty() ? "" : " (",
                r.worst_gradient.c_str(), r.worst_gradient.empty() ? "" : ")", r.weights,
                r.skipped ? " (step skipped by both NaN guards)" : "");
  return line;
}

}  // namespace oanet

