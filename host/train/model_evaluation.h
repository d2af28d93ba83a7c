// The published test protocol (host/eval) applied to a model: every pair of a data set at batch
// size 1 through a backend in eval mode, the last stage's logits and E into the Evaluator, which
// also runs the RANSAC-only baseline on the same pairs.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/core/model_api.h"
#include "host/data/dataset.h"
#include "host/eval/evaluator.h"

namespace oanet {

// |progress| (may be empty) gets (pairs done, total) after each pair.
EvalReport evaluate_model(ModelBackend& backend, const Dataset& data, double geod_th,
                          const std::function<void(std::int64_t, std::int64_t)>& progress);

// One table for several evaluations of the same pairs: the RANSAC baseline once, then each
// labelled report's network rows ("<label> OANet", "<label> OANet + RANSAC") with mAP@5/10/20
// in percent, median rotation/translation errors and the inlier P/R/F.
struct LabelledReport {
  std::string label;
  const EvalReport* report = nullptr;
};
std::string format_comparison_table(const std::vector<LabelledReport>& reports);

}  // namespace oanet
