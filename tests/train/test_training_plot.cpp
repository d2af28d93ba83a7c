// The training plot's curves (host/train/training_plot.h): read from the log in bounded memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "host/train/training_log.h"
#include "host/train/training_plot.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

// A log longer than a curve keeps is thinned to at most kMaxPlotPoints points (+ the last row),
// its first and last steps drawn, while the moving average still runs over every row: with the
// loss equal to the step, its trailing mean over the window w at step s is s − (w − 1)/2.
TEST(TrainingCurves, ALongLogIsThinnedAndItsAveragesRunOverEveryRow) {
  const test::TempPath dir("");
  std::filesystem::create_directories(dir.str());
  const std::string path = dir.str() + "/log.csv";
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
