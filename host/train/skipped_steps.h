// The steps the NaN guard skipped during a run (a loss or gradient that is not finite: the update
// is not applied), and when they mean that training cannot learn: K skipped in a row (default 50)
// or every one of the run's first 20 steps. Then the run stops with TrainingStalled (the CLI's exit
// code 3), naming the cause, the pairs of the skipped batches and what to check, rather than
// exiting 0 with weights it never updated. A run that skips some steps reports the rate and the
// pairs most often in skipped batches (a pair with coordinates of 8e23 skips every batch it is in).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "base/error.h"
#include "host/core/model_api.h"
#include "host/data/data_mixture.h"

namespace oanet {

inline constexpr std::int64_t kMaxSkippedInARow = 50;
inline constexpr std::int64_t kSkippedAtTheStart = 20;

class TrainingStalled : public Error {
 public:
  using Error::Error;
};

class SkippedSteps {
 public:
  // |paths|: the training files, by MixtureIndex::source; |max_in_a_row| >= 1.
  SkippedSteps(std::vector<std::string> paths, std::int64_t max_in_a_row);

  // Counts |step| (0-based, global) with the pairs of its batch; throws TrainingStalled when it
  // ends kMaxSkippedInARow skipped steps in a row, or every step of the run so far when those are
  // the first min(kSkippedAtTheStart, |iterations_left|) of it.
  void record(std::int64_t step, const StepReport& report, const std::vector<MixtureIndex>& pairs,
              std::int64_t iterations_left);

  // "" when no step was skipped; else the rate and the pairs most often in skipped batches.
  std::string summary() const;

 private:
  std::string most_skipped_pairs(std::size_t count) const;

  std::vector<std::string> paths_;
  std::int64_t max_in_a_row_;
  std::int64_t steps_ = 0, skipped_ = 0, in_a_row_ = 0, non_finite_losses_ = 0;
  std::int64_t first_in_a_row_ = 0;  // the step that began the current run of skips
  std::map<std::pair<int, std::int64_t>, std::int64_t> pair_skips_;  // (source, index) -> steps
};

}  // namespace oanet
