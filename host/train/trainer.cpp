#include "host/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <vector>

#include "host/core/checkpoint.h"
#include "base/error.h"
#include "host/data/batching.h"
#include "host/parallel/rank_faults.h"
#include "host/train/parameter_init.h"
#include "host/train/training_checkpoint.h"
#include "host/train/training_plot.h"

namespace oanet {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string in_dir(const std::string& dir, const char* name) {
  return (std::filesystem::path(dir) / name).string();
}

// "a.h5 pairs 3, 7; b.h5 pair 2": the pairs of a batch, by file, for errors.
std::string describe_pairs(const std::vector<MixtureIndex>& pairs,
                           const std::vector<DataSource>& sources) {
  std::string text;
  for (std::size_t source = 0; source < sources.size(); ++source) {
    std::string indices;
    for (const MixtureIndex& p : pairs)
      if (static_cast<std::size_t>(p.source) == source)
        indices += (indices.empty() ? "" : ", ") + std::to_string(p.index);
    if (!indices.empty())
      text += (text.empty() ? "" : "; ") + sources[source].path + " pairs " + indices;
  }
  return text;
}

bool due(std::int64_t steps_done, std::int64_t interval, std::int64_t iterations) {
  return steps_done % interval == 0 || steps_done == iterations;
}

std::vector<Dataset> open_train_sets(const TrainOptions& options) {
  options.validate();
  std::vector<Dataset> sets;
  for (const DataSource& source : options.train_sets) sets.emplace_back(source.path, options.data);
  return sets;
}

std::vector<std::string> paths_of(const std::vector<DataSource>& sources) {
  std::vector<std::string> paths;
  for (const DataSource& source : sources) paths.push_back(source.path);
  return paths;
}

std::vector<std::int64_t> sizes_of(const std::vector<Dataset>& sets) {
  std::vector<std::int64_t> sizes;
  for (const Dataset& set : sets) sizes.push_back(set.size());
  return sizes;
}

std::vector<double> weights_of(const std::vector<DataSource>& sources) {
  std::vector<double> weights;
  for (const DataSource& source : sources) weights.push_back(source.weight);
  return weights;
}

// The seed's initialisation, or the weights of options.init_path (--init: the same model).
ModelState<float> starting_state(const TrainOptions& options) {
  if (options.init_path.empty()) return initial_model_state(options.model, options.seed);
  const Checkpoint checkpoint = load_checkpoint(options.init_path);
  check_same_model(options.model, checkpoint.config, options.init_path, "--init");
  return checkpoint.state;
}

}  // namespace

std::string last_checkpoint_path(const std::string& out_dir) {
  return in_dir(out_dir, "checkpoint_last.h5");
}
std::string best_checkpoint_path(const std::string& out_dir) {
  return in_dir(out_dir, "checkpoint_best.h5");
}

Trainer::Trainer(TrainOptions options, std::unique_ptr<ModelBackend> backend,
                 std::unique_ptr<ModelBackend> reference, parallel::Communicator* ranks)
    : options_(std::move(options)),
      backend_(std::move(backend)),
      reference_(std::move(reference)),
      ranks_(ranks ? *ranks : single_rank_),
      train_sets_(open_train_sets(options_)),
      val_data_(options_.val_path, options_.data),
      sampler_(sizes_of(train_sets_), weights_of(options_.train_sets), options_.seed),
      skipped_steps_(paths_of(options_.train_sets), options_.max_skipped_in_a_row) {
  OANET_CHECK(backend_, "no backend to train on");
  OANET_CHECK(options_.compare_every == 0 || reference_ || !ranks_.root(),
              "--compare-cpu needs a CPU reference backend");
  OANET_CHECK(val_data_.size() > 0, "the validation set ", options_.val_path, " has no pairs");
  // One file's epoch sampler would cut every batch to the file (2147483647 became 16).
  OANET_CHECK(train_sets_.size() > 1 || options_.batch_size <= train_sets_[0].size(),
              "--train_batch_size ", options_.batch_size, " is more than the ",
              train_sets_[0].size(), " pairs of ", options_.train_sets[0].path,
              ": give at most that many (a batch is drawn from one epoch of the file)");
  for (const Dataset& set : train_sets_)
    OANET_CHECK(set.side_channels() == options_.model.side_channels,
                "internal: data and model side channels differ");
}

void Trainer::set_observer(std::function<void(const TrainingProgress&)> observer) {
  observer_ = std::move(observer);
}

void Trainer::set_stop_request(std::function<int()> stop_requested) {
  stop_requested_ = std::move(stop_requested);
}

void Trainer::start_fresh() {
  const ModelState<float> initial = starting_state(options_);
  backend_->set_state(initial);
  AdamState adam;
  adam.m.assign(initial.parameters.size(), 0.0f);
  adam.v.assign(initial.parameters.size(), 0.0f);
  backend_->set_adam_state(adam);
  step_ = 0;
  skipped_ = 0;
  best_score_ = -1;
  best_step_ = -1;
}

void Trainer::resume_from_checkpoint() {
  const std::string path = last_checkpoint_path(options_.out_dir);
  OANET_CHECK(std::filesystem::exists(path), "--resume: ", path,
              " does not exist; run without --resume to start training in ", options_.out_dir);
  const Checkpoint checkpoint = load_checkpoint(path);
  const TrainingState state = get_training_state(checkpoint, path);
  check_resume_compatible(options_, sizes_of(train_sets_), checkpoint, state, path);
  backend_->set_state(checkpoint.state);
  backend_->set_adam_state(checkpoint.adam);
  sampler_.restore(state.sampler);
  step_ = checkpoint.global_step;
  skipped_ = state.skipped;
  best_score_ = state.best_score;
  best_step_ = state.best_step;
}

void Trainer::write_checkpoint(const std::string& path) const {
  Checkpoint checkpoint;
  checkpoint.config = options_.model;
  checkpoint.state = backend_->state();
  checkpoint.adam = backend_->adam_state();
  checkpoint.global_step = step_;
  TrainingState state;
  state.seed = options_.seed;
  state.sampler = sampler_.state();
  state.train_weights = weights_of(options_.train_sets);
  state.train_sizes = sizes_of(train_sets_);
  state.skipped = skipped_;
  state.best_score = best_score_;
  state.best_step = best_step_;
  state.batch_size = options_.batch_size;
  state.data = options_.data;
  put_training_state(state, checkpoint);
  checkpoint.metadata.text["device"] = backend_->name();
  save_checkpoint(path, checkpoint);
}

Batch Trainer::next_batch() {
  const MixtureBatch sampled = sampler_.next(options_.batch_size);
  std::vector<Sample> samples;
  samples.reserve(sampled.pairs.size());
  for (const MixtureIndex& p : sampled.pairs)
    samples.push_back(train_sets_[static_cast<std::size_t>(p.source)].pair(p.index));
  batch_pairs_ = sampled.pairs;
  return make_batch(samples, sampled.crop_seed);
}

ValidationResult Trainer::validate() {
  return validate_model(*backend_, val_data_, options_.loss.obj_geod_th, options_.val_max_pairs,
                        needs_ransac(options_.select));
}

StepReport Trainer::train_on(const Batch& batch) {
  StepReport report;
  last_comparison_.reset();
  AdamConfig adam = options_.adam;
  adam.lr = options_.lr.rate(options_.adam.lr, step_, options_.iterations);
  const bool compare = options_.compare_every > 0 && step_ % options_.compare_every == 0;
  if (compare) {
    const ComparisonResult result = compare_training_step(*backend_, reference_.get(), batch,
                                                          step_, options_.loss, adam, report);
    if (!ranks_.root()) return finish_step(report);
    if (compare_log_) compare_log_->append(result, options_.compare_tolerance);
    if (!(result.checked_error() <= options_.compare_tolerance))
      throw ComparisonFailure(describe_comparison(result, backend_->name(), reference_->name()) +
                              detail::concat(" exceeds the tolerance ", options_.compare_tolerance,
                                             " (--compare-tol); see docs/training.md"));
    last_comparison_ = result;
  } else {
    report = backend_->train_step(batch, step_, options_.loss, adam);
  }
  return finish_step(report);
}

StepReport Trainer::finish_step(const StepReport& report) {
  if (report.skipped) ++skipped_;
  ++step_;
  return report;
}

TrainingSummary Trainer::run() {
  const bool root = ranks_.root();
  if (root) {
    std::error_code folder_error;
    std::filesystem::create_directories(options_.out_dir, folder_error);
    OANET_CHECK(!folder_error, "cannot create the output folder '", options_.out_dir,
                "' (--out): ", folder_error.message());
  }
  if (options_.resume)
    resume_from_checkpoint();
  else
    start_fresh();

  TrainingSummary summary;
  summary.first_step = step_;
  summary.last_checkpoint = last_checkpoint_path(options_.out_dir);
  summary.best_checkpoint = best_checkpoint_path(options_.out_dir);
  summary.log_path = in_dir(options_.out_dir, "training_log.csv");
  summary.plot_path = in_dir(options_.out_dir, "training_curves.png");
  const std::int64_t resume_step = options_.resume ? step_ : -1;
  std::optional<TrainingLog> log;  // rank 0's
  if (root) log.emplace(summary.log_path, options_.model.stages(), resume_step);
  if (root && options_.compare_every > 0) {
    summary.compare_path = in_dir(options_.out_dir, "compare_cpu.csv");
    compare_log_.emplace(summary.compare_path, resume_step);
  }

  const Clock::time_point run_start = Clock::now();
  // Every rank takes the same decision (one collective a step when there are several).
  const auto stop = [&] {
    summary.stop_code = static_cast<int>(
        parallel::max_over_ranks(ranks_, stop_requested_ ? stop_requested_() : 0, "stop request"));
    return summary.stop_code != 0;
  };
  bool saved = false;  // checkpoint_last.h5 holds the current step
  while (step_ < options_.iterations && !stop()) {
    parallel::inject_rank_fault(ranks_, step_);
    const Batch batch = next_batch();
    const Clock::time_point step_start = Clock::now();
    StepReport report;
    try {
      report = train_on(batch);
    } catch (const ShapeTooLarge& e) {
      throw e.in(detail::concat("the batch of ", describe_pairs(batch_pairs_, options_.train_sets),
                                " (cropped to N = ", batch.points, ")"));
    } catch (const parallel::RankFailure& e) {
      throw parallel::RankFailure(detail::concat("step ", step_, ": ", e.what()));
    }
    const double step_seconds = seconds_since(step_start);
    ++summary.steps_run;
    skipped_steps_.record(step_ - 1, report, batch_pairs_, options_.iterations - step_);
    saved = due(step_, options_.save_interval, options_.iterations);
    if (!root) continue;

    LogRow row;
    row.step = step_ - 1;
    row.loss = report.loss_total;
    row.stages = report.stages;
    row.stages.resize(static_cast<std::size_t>(options_.model.stages()));
    row.skipped = skipped_;
    row.degenerate = report.degenerate_samples;
    row.pairs_per_s = static_cast<double>(batch.batch) / std::max(step_seconds, 1e-9);

    TrainingProgress progress;
    if (due(step_, options_.val_interval, options_.iterations)) {
      row.validation = validate();
      progress.validation = row.validation;
      const double score = selection_score(*row.validation, options_.select);
      if (improves(score, best_score_)) {
        best_score_ = score;
        best_step_ = step_;
        write_checkpoint(summary.best_checkpoint);
      }
    }
    log->append(row);
    if (saved) {
      write_checkpoint(summary.last_checkpoint);
      write_training_plot(log->path(), options_.model.stages(), summary.plot_path);
      progress.checkpoint_saved = true;
    }

    if (observer_) {
      progress.step = row.step;
      progress.iterations = options_.iterations;
      progress.loss = row.loss;
      progress.pairs_per_s = row.pairs_per_s;
      progress.skipped = skipped_;
      progress.step_skipped = report.skipped;
      progress.best_score = best_score_;
      progress.comparison = last_comparison_;
      observer_(progress);
    }
  }
  compare_log_.reset();
  summary.stopped = step_ < options_.iterations;
  if (root && summary.stopped && !saved) {
    write_checkpoint(summary.last_checkpoint);
    write_training_plot(log->path(), options_.model.stages(), summary.plot_path);
  }
  if (root && summary.steps_run == 0)
    write_training_plot(log->path(), options_.model.stages(), summary.plot_path);
  summary.seconds = seconds_since(run_start);
  summary.skipped = skipped_;
  summary.skipped_steps = skipped_steps_.summary();
  summary.best_score = best_score_;
  summary.best_step = best_step_;
  return summary;
}

}  // namespace oanet
