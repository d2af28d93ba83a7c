// Training on the Vulkan network with --compare-cpu at every step, under the validation layer: the
// device and the CPU reference agree within the default tolerance, and no validation message is
// raised. Skipped (with the reason) on a machine without a Vulkan device.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "host/train/trainer.h"
#include "layers/vulkan_backend.h"
#include "tests/support/vulkan_test_context.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

TEST(VulkanTraining, AgreesWithTheCpuReferenceAtEveryStep) {
  std::string why;
  rt::Context* context = test::vulkan_context_if_any(why);
  if (!context) GTEST_SKIP() << "no Vulkan device: " << why;
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.iterations = 4;
  o.compare_every = 1;  // default tolerance (0.1, docs/training.md)
  Trainer trainer(o, std::make_unique<layers::VulkanBackend>(o.model, *context),
                  std::make_unique<reference::CpuBackend>(o.model));
  TrainingSummary summary;
  ASSERT_NO_THROW(summary = trainer.run());
  EXPECT_EQ(summary.steps_run, 4);

  std::ifstream log(summary.compare_path);
  std::string line;
  int rows = -1;  // header
  while (std::getline(log, line)) ++rows;
  EXPECT_EQ(rows, 4);
  test::expect_no_validation_messages(*context);
}

}  // namespace
}  // namespace oanet
