#include "host/train/skipped_steps.h"

#include <algorithm>
#include <cmath>

namespace oanet {

SkippedSteps::SkippedSteps(std::vector<std::string> paths, std::int64_t max_in_a_row)
    : paths_(std::move(paths)), max_in_a_row_(max_in_a_row) {}

void SkippedSteps::record(std::int64_t step, const StepReport& report,
                          const std::vector<MixtureIndex>& pairs, std::int64_t iterations_left) {
  const bool at_start = in_a_row_ == steps_;  // every step of this run so far was skipped
  ++steps_;
  if (!report.skipped) {
    in_a_row_ = 0;
    return;
  }
  if (in_a_row_ == 0) first_in_a_row_ = step;
  ++in_a_row_;
  ++skipped_;
  if (!std::isfinite(report.loss_total)) ++non_finite_losses_;
  for (const MixtureIndex& p : pairs) ++pair_skips_[{p.source, p.index}];
  const bool whole_start =
      at_start && in_a_row_ >= std::min(kSkippedAtTheStart, steps_ + iterations_left);
  if (in_a_row_ < max_in_a_row_ && !whole_start) return;
  throw TrainingStalled(detail::concat(
      "training cannot learn: the NaN guard skipped ", in_a_row_, " steps in a row (steps ",
      first_in_a_row_, "..", step, whole_start ? ", every step of the run" : "",
      "), so no update was applied; the ", non_finite_losses_ > 0 ? "loss" : "gradient",
      " was not finite (NaN or Inf) on the batches "
      "of ",
      most_skipped_pairs(8),
      ". Check those pairs' coordinates and labels (e.g. `oanet eval` on the file), and that "
      "--train_lr and the loss weights (--loss_classif, --loss_essential) are not too large for "
      "float32; --max_skipped_in_a_row sets how many skipped steps stop a run"));
}

std::string SkippedSteps::summary() const {
  if (skipped_ == 0) return "";
  return detail::concat("the NaN guard skipped ", skipped_, " of ", steps_, " steps (",
                        100.0 * static_cast<double>(skipped_) / static_cast<double>(steps_),
                        "%); pairs most often in skipped batches: ", most_skipped_pairs(3));
}

// "a.h5 pair 3 (12 steps), b.h5 pair 9 (4 steps)": the pairs of the most skipped batches.
std::string SkippedSteps::most_skipped_pairs(std::size_t count) const {
  std::vector<std::pair<std::pair<int, std::int64_t>, std::int64_t>> pairs(pair_skips_.begin(),
                                                                           pair_skips_.end());
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string text;
  for (std::size_t i = 0; i < pairs.size() && i < count; ++i) {
    const auto& [pair, steps] = pairs[i];
    const std::size_t source = static_cast<std::size_t>(pair.first);
    text += detail::concat(i ? ", " : "", source < paths_.size() ? paths_[source] : "?", " pair ",
                           pair.second, " (", steps, steps == 1 ? " step)" : " steps)");
  }
  if (pairs.size() > count) text += detail::concat(" and ", pairs.size() - count, " more");
  return text;
}

}  // namespace oanet
