// oanet train --init (alias --checkpoint): a run that starts from a checkpoint's weights (fine-tuning an imported
// published model) instead of the seed's; another model, or a PyTorch file, is refused.
#include <gtest/gtest.h>

#include <fstream>

#include "host/core/checkpoint.h"
#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "tests/support/cli_run.h"
#include "tests/support/expect_error.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

TEST(InitCheckpoint, TrainingStartsFromTheCheckpointsWeights) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.iterations = o.val_interval = o.save_interval = 1;
  o.adam.lr = 1e-30;  // the step leaves the weights where they started
  Checkpoint start;
  start.config = o.model;
  start.state = initial_model_state(o.model, 99);
  o.init_path = dir.file("start.h5");
  save_checkpoint(o.init_path, start);
  Trainer(o, test::cpu_backend(o), nullptr).run();
  const Checkpoint after = load_checkpoint(last_checkpoint_path(o.out_dir));
  ASSERT_EQ(after.state.parameters.size(), start.state.parameters.size());
  const std::vector<float> seed_weights = initial_model_state(o.model, o.seed).parameters;
  for (std::size_t i = 0; i < start.state.parameters.size(); ++i)
    ASSERT_NEAR(after.state.parameters[i], start.state.parameters[i], 1e-20) << i;
  EXPECT_NE(after.state.parameters, seed_weights);
  EXPECT_EQ(after.global_step, 1);
  EXPECT_EQ(after.adam.step, 1);  // Adam starts fresh
}

TEST(InitCheckpoint, AnotherModelOrModeIsRefusedNamingTheOption) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  Checkpoint other;
  other.config = o.model;
  other.config.use_fundamental = true;
  other.state = initial_model_state(other.config, 1);
  o.init_path = dir.file("other.h5");
  save_checkpoint(o.init_path, other);
  test::expect_error_naming([&] { Trainer(o, test::cpu_backend(o), nullptr).run(); },
                            {"--init: use_fundamental is 0", "other.h5", "has 1"});
  o.resume = true;
  test::expect_error_naming([&] { o.validate(); }, {"--init", "--resume"});
}

TEST(InitCheckpoint, APyTorchFileExitsThreeNamingTheImportTool) {
  test::TempDir dir;
  const TrainOptions o = test::small_run(dir);
  const std::string pth = dir.file("model_best.pth");
  std::ofstream(pth, std::ios::binary) << std::string("PK\x03\x04", 4) << "archive/data.pkl";
  for (const std::string& command :
       {"train --device cpu --data " + o.train_sets[0].path + " --val " + o.val_path + " --out " +
            dir.file("run") + " --net_channels 16 --clusters 8 --net_depth 4 --checkpoint " + pth,
        "eval " + o.val_path + " --device cpu --checkpoint " + pth}) {
    const test::CliResult r = test::run_cli(command);
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("tools/import_pytorch_checkpoint.py " + pth), std::string::npos)
        << r.output;
  }
}

}  // namespace
}  // namespace oanet
