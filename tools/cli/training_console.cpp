#include "tools/cli/training_console.h"

#include <unistd.h>

#include <cstdio>
#include <memory>

#include "tools/cli/exit_codes.h"
#include "tools/cli/progress.h"
#include "tools/cli/stop_signals.h"

namespace oanet::cli {

// A whole line printed while a progress bar may be drawn on the same terminal.
void print_above_progress(const std::string& line) {
  const bool shared_terminal = isatty(fileno(stdout)) && isatty(fileno(stderr));
  std::fprintf(stdout, "%s%s\n", shared_terminal ? "\r\x1b[2K" : "", line.c_str());
  std::fflush(stdout);
}

std::string describe_validation(std::int64_t steps, const ValidationResult& v, double best,
                                Selection select) {
  char line[320];
  int used = std::snprintf(line, sizeof line,
                           "validation after %lld steps (%lld pairs): network mAP@20 %.1f%% "
                           "mAP@5 %.1f%%, P %.2f R %.2f F %.2f",
                           static_cast<long long>(steps), static_cast<long long>(v.pairs),
                           100 * v.map20, 100 * v.map5, v.precision, v.recall, v.f_score);
  if (v.with_ransac)
    used += std::snprintf(line + used, sizeof line - used,
                          "; + RANSAC mAP@20 %.1f%% mAP@5 %.1f%%", 100 * v.map20_ransac,
                          100 * v.map5_ransac);
  std::snprintf(line + used, sizeof line - used, " (best %s %.3f)", selection_name(select), best);
  return line;
}

int run_training(Trainer& trainer, TrainingSummary& summary, const std::string& resume_command,
                 bool root) {
  const StopSignals signals;
  trainer.set_stop_request([&] { return signals.received(); });
  if (!root) {
    summary = trainer.run();
    return summary.stopped ? 128 + summary.stop_code : kExitOk;
  }
  std::unique_ptr<ProgressBar> bar;
  std::int64_t first = -1;
  trainer.set_observer([&](const TrainingProgress& p) {
    if (first < 0) {
      first = p.step;
      bar = std::make_unique<ProgressBar>("train", p.iterations - first, "steps");
    }
    if (p.comparison)
      print_above_progress(describe_comparison(*p.comparison, trainer.backend().name(), "cpu"));
    if (p.step_skipped)
      print_above_progress("step " + std::to_string(p.step) +
                           " skipped: a gradient was NaN or Inf (NaN guard; " +
                           std::to_string(p.skipped) + " so far)");
    if (p.validation)
      print_above_progress(describe_validation(p.step + 1, *p.validation, p.best_score,
                                               trainer.options().select));
    char status[160];
    std::snprintf(status, sizeof status, "step %lld loss=%.4f %.1f pairs/s skipped=%lld",
                  static_cast<long long>(p.step + 1), p.loss, p.pairs_per_s,
                  static_cast<long long>(p.skipped));
    bar->update(p.step + 1 - first, status);
  });
  try {
    summary = trainer.run();
  } catch (const ComparisonFailure& e) {
    if (bar) bar->finish();
    std::fprintf(stderr, "oanet train: --compare-cpu failed: %s\n", e.what());
    return kExitFailed;
  }
  if (bar) bar->finish();
  std::printf("trained steps %lld..%lld on %s in %.1f s; NaN guard skipped %lld step(s)\n",
              static_cast<long long>(summary.first_step),
              static_cast<long long>(summary.first_step + summary.steps_run),
              trainer.backend().name().c_str(), summary.seconds,
              static_cast<long long>(summary.skipped));
  if (!summary.skipped_steps.empty()) std::printf("%s\n", summary.skipped_steps.c_str());
  std::printf("best validation %s %.3f after %lld steps\n",
              selection_name(trainer.options().select), summary.best_score,
              static_cast<long long>(summary.best_step));
  std::printf("files: %s\n       %s\n       %s\n       %s\n", summary.last_checkpoint.c_str(),
              summary.best_checkpoint.c_str(), summary.log_path.c_str(),
              summary.plot_path.c_str());
  if (!summary.compare_path.empty()) std::printf("       %s\n", summary.compare_path.c_str());
  if (!summary.stopped) return kExitOk;
  std::printf("stopped by %s after step %lld: %s holds it; continue with\n  %s\n",
              signal_name(summary.stop_code),
              static_cast<long long>(summary.first_step + summary.steps_run),
              summary.last_checkpoint.c_str(), resume_command.c_str());
  std::fflush(stdout);
  return 128 + summary.stop_code;
}

}  // namespace oanet::cli
