// Training and evaluating in fundamental mode (--use_fundamental): a short CPU run learns, the
// checkpoint records the mode and `oanet eval` applies it by itself, the Vulkan network agrees
// with the CPU reference, and the inputs the mode needs are checked.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/dump_file.h"
#include "host/train/parameter_init.h"
#include "host/train/trainer.h"
#include "layers/vulkan_backend.h"
#include "tests/support/cli_run.h"
#include "tests/support/expect_error.h"
#include "tests/support/vulkan_test_context.h"
#include "tests/train/train_test_util.h"

namespace oanet {
namespace {

TrainOptions fundamental_run(const test::TempDir& dir, std::int64_t train_pairs = 48) {
  TrainOptions o = test::small_run(dir, train_pairs, 96);
  o.data.use_fundamental = true;
  o.model.use_fundamental = true;
  return o;
}

ValidationResult untrained_score(const TrainOptions& o) {
  reference::CpuBackend untrained(o.model);
  untrained.set_state(initial_model_state(o.model, o.seed));
  return validate_model(untrained, Dataset(o.val_path, o.data), o.loss.obj_geod_th, 0);
}

TEST(FundamentalTraining, ShortCpuRunBeatsTheUntrainedModel) {
  test::TempDir dir;
  TrainOptions o = fundamental_run(dir, 64);
  o.iterations = 40;
  o.val_interval = 20;
  o.save_interval = 40;
  o.batch_size = 8;
  o.adam.lr = 5e-3;
  o.loss.loss_essential_init_iter = 20;
  const ValidationResult before = untrained_score(o);
  Trainer trainer(o, test::cpu_backend(o), nullptr);
  const TrainingSummary summary = trainer.run();
  EXPECT_EQ(summary.skipped, 0);
  // The score is the calibrated pose of the network's F taken back to E (validation.cpp), and
  // the inlier F-score: both must beat the untrained model's by a clear margin.
  EXPECT_GT(summary.best_score, before.map20 + 0.04)
      << "untrained mAP@20 " << before.map20 << ", best trained " << summary.best_score;
  Dataset val(o.val_path, o.data);
  const ValidationResult after = validate_model(trainer.backend(), val, o.loss.obj_geod_th, 0);
  EXPECT_GT(after.f_score, before.f_score + 0.2);
  RecordProperty("untrained_map20", std::to_string(before.map20));
  RecordProperty("best_map20", std::to_string(summary.best_score));
  RecordProperty("untrained_f", std::to_string(before.f_score));
  RecordProperty("trained_f", std::to_string(after.f_score));
}

TEST(FundamentalTraining, CheckpointRecordsTheModeAndEvalAppliesIt) {
  test::TempDir dir;
  TrainOptions o = fundamental_run(dir);
  o.iterations = o.val_interval = o.save_interval = 2;
  Trainer trainer(o, test::cpu_backend(o), nullptr);
  const TrainingSummary summary = trainer.run();
  const Checkpoint checkpoint = load_checkpoint(summary.last_checkpoint);
  EXPECT_TRUE(checkpoint.config.use_fundamental);

  // oanet eval without --use_fundamental: the checkpoint's mode applies; the network's score is
  // the one the trainer's validation computes for the same weights.
  const std::string json = dir.file("eval.json");
  const test::CliResult r = test::run_cli("eval " + o.val_path + " --device cpu --checkpoint " +
                                          summary.last_checkpoint + " --json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("fundamental mode"), std::string::npos) << r.output;
  std::ifstream in(json);
  const nlohmann::json report = nlohmann::json::parse(in);
  reference::CpuBackend backend(o.model);
  backend.set_state(checkpoint.state);
  const ValidationResult v = validate_model(backend, Dataset(o.val_path, o.data), 1e-4, 0);
  EXPECT_NEAR(report["methods"][0]["map20"].get<double>(), v.map20, 1e-12) << report["methods"];
  for (const auto& pair : report["per_pair"]) {
    EXPECT_LE(pair["network"]["rotation_deg"].get<double>(), 180.0);
    EXPECT_LE(pair["network"]["translation_deg"].get<double>(), 90.0);
  }
  // --use_fundamental with it agrees; resuming in the other mode is refused.
  EXPECT_EQ(test::run_cli("eval " + o.val_path + " --device cpu --max-pairs 1 --use_fundamental "
                          "--checkpoint " + summary.last_checkpoint)
                .exit_code,
            0);
  TrainOptions essential = o;
  essential.data.use_fundamental = essential.model.use_fundamental = false;
  essential.resume = true;
  test::expect_error_naming(
      [&] { Trainer(essential, test::cpu_backend(essential), nullptr).run(); },
      {"use_fundamental"});
}

TEST(FundamentalTraining, EvalOfAnEssentialModelRefusesUseFundamental) {
  test::TempDir dir;
  TrainOptions o = test::small_run(dir);
  o.iterations = 1;
  Trainer trainer(o, test::cpu_backend(o), nullptr);
  const TrainingSummary summary = trainer.run();
  const test::CliResult r = test::run_cli("eval " + o.val_path + " --device cpu --use_fundamental "
                                          "--checkpoint " + summary.last_checkpoint);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("essential-mode model"), std::string::npos) << r.output;
}

TEST(FundamentalTraining, TrainOnADumpWithoutIntrinsicsExitsThreeNamingTheField) {
  test::TempDir dir;
  const TrainOptions o = fundamental_run(dir);
  const std::string bad = dir.file("no_focal.h5");
  {
    const Hdf5File source(o.val_path, Hdf5File::Mode::kRead);
    DumpWriter writer(bad);
    for (std::int64_t i = 0; i < 4; ++i) {
      PairRecord r = read_pair_record(source, i);
      if (i == 2) r.f1 = {-1, 500};
      writer.append(r);
    }
    writer.commit();
  }
  const test::CliResult r =
      test::run_cli("train --device cpu --use_fundamental --train_iter 2 --train_batch_size 4 "
                    "--net_channels 8 --clusters 4 --net_depth 4 --data " + bad + " --val " +
                    bad + " --out " + dir.file("run"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no_focal.h5: pair 2, field 'f1s'"), std::string::npos) << r.output;
}

TEST(FundamentalTraining, VulkanAgreesWithTheCpuReferenceAtEveryStep) {
  std::string why;
  rt::Context* context = test::vulkan_context_if_any(why);
  if (!context) GTEST_SKIP() << "no Vulkan device: " << why;
  test::TempDir dir;
  TrainOptions o = fundamental_run(dir);
  o.iterations = 2;
  o.compare_every = 1;  // every loss (the L2 of the F taken back to E included), logits, weights
  Trainer trainer(o, std::make_unique<layers::VulkanBackend>(o.model, *context),
                  std::make_unique<reference::CpuBackend>(o.model));
  TrainingSummary summary;
  ASSERT_NO_THROW(summary = trainer.run());
  EXPECT_EQ(summary.steps_run, 2);
  test::expect_no_validation_messages(*context);
}

}  // namespace
}  // namespace oanet
