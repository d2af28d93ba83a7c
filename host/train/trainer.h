// The training loop of `oanet train` (core/train.py, oanet-implementation.md §3.5–3.6): batches
// from the seeded epoch sampler, one train_step per batch on the chosen backend, the NaN guard
// counted, validation every val_intv steps with the best checkpoint kept, the last checkpoint
// every save_intv steps, a CSV log and the curves, and `--compare-cpu` against a second backend.
//
// Files in options.out_dir:
//   checkpoint_last.h5   every save_intv steps and at the end; --resume continues from it
//   checkpoint_best.h5   whenever the --select validation score is at least the best so far
//   training_log.csv     one row per step (training_log.h)
//   training_curves.png  rewritten with every checkpoint
//   compare_cpu.csv      with --compare-cpu
//
// Resume is exact: the checkpoint holds weights, BatchNorm statistics, Adam moments and step,
// the sampler position (which fixes the data order and every crop) and the NaN-guard count, so
// a resumed run computes bit for bit what the uninterrupted run would have.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "host/core/model_api.h"
#include "host/data/data_mixture.h"
#include "host/data/dataset.h"
#include "host/parallel/communicator.h"
#include "host/train/backend_comparison.h"
#include "host/train/compare_log.h"
#include "host/train/skipped_steps.h"
#include "host/train/train_options.h"
#include "host/train/training_log.h"
#include "host/train/validation.h"

namespace oanet {

// What the observer sees after each step (for the progress bar).
struct TrainingProgress {
  std::int64_t step = 0;        // the step just run (0-based)
  std::int64_t iterations = 0;  // train_iter
  double loss = 0;
  double pairs_per_s = 0;
  std::int64_t skipped = 0;
  bool step_skipped = false;
  double best_score = 0;
  std::optional<ValidationResult> validation;  // when this step validated
  std::optional<ComparisonResult> comparison;  // when this step compared
  bool checkpoint_saved = false;
};

struct TrainingSummary {
  std::int64_t first_step = 0;  // 0, or the resumed step
  std::int64_t steps_run = 0;
  std::int64_t skipped = 0;     // NaN-guard skips over the whole run (resumed part included)
  double best_score = 0;        // best validation score of options.select
  std::int64_t best_step = -1;  // steps trained when it was reached
  double seconds = 0;
  std::string last_checkpoint, best_checkpoint, log_path, plot_path, compare_path;
  std::string skipped_steps;  // SkippedSteps::summary() of this run: "" when none was skipped
  bool stopped = false;  // the stop request ended the run early (checkpoint_last.h5 written)
  int stop_code = 0;     // what the stop request returned: the largest over the ranks
};

class Trainer {
 public:
  // |reference| (may be null) is the CPU backend for --compare-cpu; it must be given when
  // options.compare_every > 0, on rank 0 only. Validates |options| and opens both data sets.
  // Data-parallel training (docs/parallel.md): |ranks| are the ranks |backend| trains with
  // (a parallel::DataParallelBackend); rank 0 alone validates and writes the output folder, and
  // a stop request on any rank stops every rank after the same step.
  Trainer(TrainOptions options, std::unique_ptr<ModelBackend> backend,
          std::unique_ptr<ModelBackend> reference, parallel::Communicator* ranks = nullptr);

  void set_observer(std::function<void(const TrainingProgress&)> observer);
  // Asked between steps (SIGINT/SIGTERM/SIGHUP in `oanet train`: the signal): when it returns
  // non-zero on any rank, run() writes checkpoint_last.h5 at the step reached, so that --resume
  // continues exactly, and returns with summary.stopped and the code in summary.stop_code on every
  // rank (a signal sent to one rank is the exit status of all).
  void set_stop_request(std::function<int()> stop_requested);

  // Trains to options.iterations, from scratch (from options.init_path's weights when given) or
  // (options.resume) from checkpoint_last.h5.
  TrainingSummary run();

  // One guarded step on an explicit batch at the current step: the unit run() repeats. Counts a
  // skipped step. Public so that a caller can drive training with batches of its own.
  StepReport train_on(const Batch& batch);

  ModelBackend& backend() { return *backend_; }
  const TrainOptions& options() const { return options_; }
  std::int64_t step() const { return step_; }
  std::int64_t skipped() const { return skipped_; }

 private:
  void start_fresh();
  void resume_from_checkpoint();
  void write_checkpoint(const std::string& path) const;
  Batch next_batch();
  ValidationResult validate();
  StepReport finish_step(const StepReport& report);  // counts the step (and a skip)

  TrainOptions options_;
  std::unique_ptr<ModelBackend> backend_;
  std::unique_ptr<ModelBackend> reference_;
  parallel::SingleRank single_rank_;
  parallel::Communicator& ranks_;
  std::function<void(const TrainingProgress&)> observer_;
  std::function<int()> stop_requested_;
  std::vector<Dataset> train_sets_;
  Dataset val_data_;
  MixtureSampler sampler_;
  SkippedSteps skipped_steps_;             // of this run
  std::vector<MixtureIndex> batch_pairs_;  // the pairs of the batch next_batch() made last
  std::int64_t step_ = 0;
  std::int64_t skipped_ = 0;
  double best_score_ = -1;  // below any score: the first validation always saves a best
  std::int64_t best_step_ = -1;
  std::optional<ComparisonResult> last_comparison_;
  std::optional<CompareLog> compare_log_;  // open during run()
};

// Paths of the run's files inside |out_dir|.
std::string last_checkpoint_path(const std::string& out_dir);
std::string best_checkpoint_path(const std::string& out_dir);

}  // namespace oanet
