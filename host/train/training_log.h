// The CSV log of a training run, one row per step: the losses of every stage, the NaN-guard count,
// throughput, and the validation metrics on the steps that validated. It is also the history the
// curves are drawn from, and it survives --resume: rows after the resumed step are dropped (they
// will be recomputed identically), the rest kept.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "host/core/append_file.h"
#include "host/core/model_api.h"
#include "host/train/validation.h"

namespace oanet {

struct LogRow {
  std::int64_t step = 0;             // 0-based
  double loss = 0;                   // loss_total (NaN on a skipped step)
  std::vector<StageLosses> stages;   // one per model stage
  std::int64_t skipped = 0;          // NaN-guard skips so far (cumulative)
  std::int64_t degenerate = 0;       // degenerate eight-point samples in this step
  double pairs_per_s = 0;            // training throughput of this step
  std::optional<ValidationResult> validation;  // after this step, when it validated
};

// The header of a log for a model with |stages| stages.
std::string log_header(int stages);

class TrainingLog {
 public:
  // Starts |path| afresh when |resume_step| < 0; otherwise keeps the rows of steps before
  // |resume_step| from the existing file (which must exist and have the header for |stages|).
  TrainingLog(std::string path, int stages, std::int64_t resume_step);

  void append(const LogRow& row);  // written and flushed at once
  // The log keeps no history in memory, so that a long run's memory stays flat (tools/soak.sh):
  // its rows are read back from the file (visit_training_log, read_training_log).
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int stages_;
  std::optional<AppendFile> out_;  // after the rewrite
};

// Calls |visit| on each row of a log written by TrainingLog, in order, one row in memory at a time
// (throws oanet::Error naming the file and line when it is not such a log).
void visit_training_log(const std::string& path, int stages,
                        const std::function<void(const LogRow&)>& visit);
// Every row of such a log.
std::vector<LogRow> read_training_log(const std::string& path, int stages);

}  // namespace oanet
