#include "host/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <vector>

#include "host/core/checkpoint.h"
#include "host/core/error.h"
#include "host/data/batching.h"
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

std::string join(const std::vector<std::int64_t>& values) {
  std::string text;
  for (std::int64_t v : values) text += (text.empty() ? "" : ", ") + std::to_string(v);
  return text;
}

bool due(std::int64_t steps_done, std::int64_t interval, std::int64_t iterations) {
  return steps_done % interval == 0 || steps_done == iterations;
}

}  // namespace

std::string last_checkpoint_path(const std::string& out_dir) {
  return in_dir(out_dir, "checkpoint_last.h5");
}
std::string best_checkpoint_path(const std::string& out_dir) {
  return in_dir(out_dir, "checkpoint_best.h5");
}

Trainer::Trainer(TrainOptions options, std::unique_ptr<ModelBackend> backend,
                 std::unique_ptr<ModelBackend> reference)
    : options_((options.validate(), std::move(options))),
      backend_(std::move(backend)),
      reference_(std::move(reference)),
      train_data_(options_.train_path, options_.data),
      val_data_(options_.val_path, options_.data),
      sampler_(train_data_.size(), options_.seed) {
  OANET_CHECK(backend_, "no backend to train on");
  OANET_CHECK(options_.compare_every == 0 || reference_,
              "--compare-cpu needs a CPU reference backend");
  OANET_CHECK(val_data_.size() > 0, "the validation set ", options_.val_path, " has no pairs");
  OANET_CHECK(train_data_.side_channels() == options_.model.side_channels,
              "internal: data and model side channels differ");
}

void Trainer::set_observer(std::function<void(const TrainingProgress&)> observer) {
  observer_ = std::move(observer);
}

void Trainer::start_fresh() {
  const ModelState<float> initial = initial_model_state(options_.model, options_.seed);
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
  check_resume_compatible(options_, checkpoint, state, path);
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
  state.sampler = sampler_.state();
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
  const SampledBatch sampled = sampler_.next(options_.batch_size);
  std::vector<Sample> samples;
  samples.reserve(sampled.indices.size());
  for (std::int64_t index : sampled.indices) samples.push_back(train_data_.pair(index));
  batch_pairs_ = sampled.indices;
  return make_batch(samples, sampled.crop_seed);
}

ValidationResult Trainer::validate() {
  return validate_model(*backend_, val_data_, options_.loss.obj_geod_th, options_.val_max_pairs);
}

StepReport Trainer::train_on(const Batch& batch) {
  StepReport report;
  last_comparison_.reset();
  const bool compare = options_.compare_every > 0 && step_ % options_.compare_every == 0;
  if (compare) {
    const ComparisonResult result = compare_training_step(
        *backend_, *reference_, batch, step_, options_.loss, options_.adam, report);
    if (compare_log_) compare_log_->append(result, options_.compare_tolerance);
    if (!(result.checked_error() <= options_.compare_tolerance))
      throw ComparisonFailure(describe_comparison(result, backend_->name(), reference_->name()) +
                              detail::concat(" exceeds the tolerance ",
                                             options_.compare_tolerance,
                                             " (--compare-tol); see docs/training.md"));
    last_comparison_ = result;
  } else {
    report = backend_->train_step(batch, step_, options_.loss, options_.adam);
  }
  if (report.skipped) ++skipped_;
  ++step_;
  return report;
}

TrainingSummary Trainer::run() {
  std::filesystem::create_directories(options_.out_dir);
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
  TrainingLog log(summary.log_path, options_.model.stages(), resume_step);
  if (options_.compare_every > 0) {
    summary.compare_path = in_dir(options_.out_dir, "compare_cpu.csv");
    compare_log_.emplace(summary.compare_path, resume_step);
  }

  const Clock::time_point run_start = Clock::now();
  while (step_ < options_.iterations) {
    const Batch batch = next_batch();
    const Clock::time_point step_start = Clock::now();
    StepReport report;
    try {
      report = train_on(batch);
    } catch (const ShapeTooLarge& e) {
      throw e.in(detail::concat(options_.train_path, ": the batch of pairs ", join(batch_pairs_),
                                " (cropped to N = ", batch.points, ")"));
    }
    const double step_seconds = seconds_since(step_start);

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
      if (row.validation->map20 > best_score_) {
        best_score_ = row.validation->map20;
        best_step_ = step_;
        write_checkpoint(summary.best_checkpoint);
      }
    }
    log.append(row);
    if (due(step_, options_.save_interval, options_.iterations)) {
      write_checkpoint(summary.last_checkpoint);
      write_training_plot(log.rows(), summary.plot_path);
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
    ++summary.steps_run;
  }
  compare_log_.reset();
  if (summary.steps_run == 0) write_training_plot(log.rows(), summary.plot_path);
  summary.seconds = seconds_since(run_start);
  summary.skipped = skipped_;
  summary.best_score = best_score_;
  summary.best_step = best_step_;
  return summary;
}

}  // namespace oanet
