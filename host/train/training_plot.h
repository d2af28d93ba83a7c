// The PNG of a training run's curves: the training loss per step (raw and a moving average, with
// the geometry term once it is on) next to the validation metrics at each validation step.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace oanet {

// The most points a curve keeps: beyond it, every k-th row (and the last) is drawn.
constexpr std::size_t kMaxPlotPoints = 2000;

// The curves of a training log, at most kMaxPlotPoints points each (+ the last row).
struct TrainingCurves {
  std::vector<double> steps, loss, loss_average, geo_average;  // per drawn step
  std::size_t window = 1;  // of the moving averages: a 50th of the rows, which they run over
  bool geometry_on = false;
  std::vector<double> validated_after, map20, map5, f_score;  // per drawn validation, percent
};

// Reads the training log at |log_path| (a TrainingLog's file for |stages| stages) twice, one row
// at a time (counting, then gathering), so that the memory a plot takes does not grow with the run.
TrainingCurves read_training_curves(const std::string& log_path, int stages);

// Draws the log's curves and writes the PNG to |path| atomically.
void write_training_plot(const std::string& log_path, int stages, const std::string& path);

}  // namespace oanet
