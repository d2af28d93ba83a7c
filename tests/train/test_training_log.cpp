// The training log (host/train/training_log.h) and the plot's curves read from it
// (host/train/training_plot.h): both keep no history in memory, so a run's memory stays flat.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "host/train/training_log.h"
#include "host/train/training_plot.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

// A log file in a fresh folder of the test's own (removed with |dir|).
std::string log_path_in(const test::TempPath& dir) {
  std::filesystem::create_directories(dir.str());
  return dir.str() + "/log.csv";
}

// What was appended comes back from the file unchanged (the values are exact in binary),
// validation rows included, and a resumed log keeps the rows before its step.
TEST(TrainingLogFile, RowsAreReadBackFromTheFile) {
  const test::TempPath dir("");
  const std::string path = log_path_in(dir);
  TrainingLog log(path, 2, -1);
  for (std::int64_t step = 0; step < 3; ++step) {
    LogRow row;
    row.step = step;
    row.loss = 0.5 + step;
    row.stages = {StageLosses{0.25, 0, 0, 0.5, 0.75, 0.25}, StageLosses{}};
    if (step == 2) row.validation = ValidationResult{0.125, 0, 0, 0, 0, 0, 4};
    log.append(row);
  }
  const std::vector<LogRow> rows = read_training_log(log.path(), 2);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].step, 1);
  EXPECT_EQ(rows[2].loss, 2.5);
  EXPECT_EQ(rows[0].stages[0].recall, 0.75);
  ASSERT_TRUE(rows[2].validation.has_value());
  EXPECT_EQ(rows[2].validation->map20, 0.125);
  EXPECT_FALSE(rows[1].validation.has_value());
  const TrainingLog resumed(path, 2, 2);
  EXPECT_EQ(read_training_log(resumed.path(), 2).size(), 2u);
}

// A log longer than a curve keeps is thinned to at most kMaxPlotPoints points (+ the last row),
// its first and last steps drawn, while the moving average still runs over every row: with the
// loss equal to the step, its trailing mean over the window w at step s is s − (w − 1)/2.
TEST(TrainingCurves, ALongLogIsThinnedAndItsAveragesRunOverEveryRow) {
  const test::TempPath dir("");
  const std::string path = log_path_in(dir);
  const std::int64_t rows = 5001;
  {
    TrainingLog log(path, 1, -1);
    for (std::int64_t step = 0; step < rows; ++step) {
      LogRow row;
      row.step = step;
      row.loss = static_cast<double>(step);
      row.stages = {StageLosses{}};
      if (step % 2 == 0) row.validation = ValidationResult{0.5, 0, 0, 0, 0, 0, 4};
      log.append(row);
    }
  }
  const TrainingCurves c = read_training_curves(path, 1);
  EXPECT_EQ(c.window, static_cast<std::size_t>(rows / 50));
  ASSERT_GE(c.steps.size(), kMaxPlotPoints / 2);
  EXPECT_LE(c.steps.size(), kMaxPlotPoints + 1);
  EXPECT_EQ(c.steps.front(), 0.0);
  EXPECT_EQ(c.steps.back(), static_cast<double>(rows - 1));
  const double w = static_cast<double>(c.window);
  for (std::size_t i = 0; i < c.steps.size(); ++i) {
    if (c.steps[i] >= w - 1) {
      ASSERT_DOUBLE_EQ(c.loss_average[i], c.steps[i] - (w - 1) / 2) << "step " << c.steps[i];
    }
  }
  EXPECT_FALSE(c.geometry_on);
  ASSERT_GE(c.validated_after.size(), kMaxPlotPoints / 2);
  EXPECT_LE(c.validated_after.size(), kMaxPlotPoints + 1);
  EXPECT_EQ(c.validated_after.back(), static_cast<double>(rows));  // validated after step 5000
  EXPECT_EQ(c.map20.back(), 50.0);
}

}  // namespace
}  // namespace oanet
