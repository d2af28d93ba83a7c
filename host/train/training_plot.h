// The PNG of a training run's curves: the training loss per step (raw and a moving average, with
// the geometry term once it is on) next to the validation metrics at each validation step.
#pragma once
#include <string>
#include <vector>

#include "host/train/training_log.h"

namespace oanet {

// Draws |rows| (a TrainingLog's history) and writes the PNG to |path| atomically.
void write_training_plot(const std::vector<LogRow>& rows, const std::string& path);

// The moving average of |values| over a trailing window of |window| (≥ 1) finite values.
std::vector<double> moving_average(const std::vector<double>& values, std::size_t window);

}  // namespace oanet
