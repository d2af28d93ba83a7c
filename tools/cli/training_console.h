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
// kExitFailed after printing why when --compare-cpu exceeded its tolerance.
int run_training(Trainer& trainer, TrainingSummary& summary);

}  // namespace oanet::cli
