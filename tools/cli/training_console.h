// What `oanet train` and `oanet demo` print while training: a progress bar with loss and pairs/s,
// a line per validation, per --compare-cpu comparison and per NaN-guard skip, and the summary.
#pragma once
#include <cstdint>
#include <string>

#include "host/train/trainer.h"

namespace oanet::cli {

// A whole line on stdout, clearing a progress bar drawn on the same terminal first.
void print_above_progress(const std::string& line);

std::string describe_validation(std::int64_t steps, const ValidationResult& v, double best,
                                Selection select);

// Runs |trainer| to the end with the progress display and fills |summary|. Returns kExitOk, or
// kExitFailed after printing why when --compare-cpu exceeded its tolerance. SIGINT or SIGTERM
// stops it after the current step (tools/cli/stop_signals.h): checkpoint_last.h5 is written, the
// files and |resume_command| (how to continue) are printed, and it returns 128 + the signal.
// Data-parallel ranks other than 0 (|root| false) print nothing.
int run_training(Trainer& trainer, TrainingSummary& summary, const std::string& resume_command,
                 bool root = true);

}  // namespace oanet::cli
