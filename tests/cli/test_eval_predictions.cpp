// oanet eval --save-predictions: the file holds what the network computed for each pair (the CPU
// reference run here on the same weights and pairs), named as the dump names the pairs, in both
// modes; and it needs a model.
#include <gtest/gtest.h>

#include <filesystem>

#include "host/core/checkpoint.h"
#include "host/cpu/fast_cpu_backend.h"
#include "host/data/batching.h"
#include "host/data/dataset.h"
#include "host/data/synthetic_pairs.h"
#include "host/eval/prediction_file.h"
#include "host/train/parameter_init.h"
#include "tests/support/cli_run.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

struct Files {
  test::TempPath data{"data.h5"}, model{"model.h5"}, predictions{"predictions.h5"};
};

Checkpoint small_model(bool fundamental) {
  Checkpoint c;
  c.config.net_channels = 8;
  c.config.clusters = 4;
  c.config.net_depth = 4;
  c.config.use_fundamental = fundamental;
  c.state = initial_model_state(c.config, 3);
  return c;
}

void check_saved_predictions(bool fundamental) {
  Files f;
  SynthOptions synth;
  synth.pairs = 4;
  synth.points = 60;
  synth.min_points = 40;
  synth.outlier_min = synth.outlier_max = 0.5;  // enough matches pass --use_ratio 1's ratio test
  write_synthetic_dataset(synth, f.data.str(), {});
  const Checkpoint checkpoint = small_model(fundamental);
  save_checkpoint(f.model.str(), checkpoint);
  const test::CliResult r =
      test::run_cli("eval " + f.data.str() + " --device cpu --use_ratio 1 --max-pairs 3 "
                    "--checkpoint " + f.model.str() + " --save-predictions " +
                    f.predictions.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const Hdf5File file(f.predictions.str(), Hdf5File::Mode::kRead);
  EXPECT_EQ(read_prediction_info(file).use_fundamental, fundamental);
  EXPECT_EQ(read_prediction_info(file).data_path, f.data.str());
  ASSERT_EQ(saved_pair_indices(file), (std::vector<std::int64_t>{0, 1, 2}));  // --max-pairs 3
  DataOptions options;
  options.use_ratio = 1;
  options.use_fundamental = fundamental;
  const Dataset data(f.data.str(), options);
  cpu::FastCpuBackend backend(checkpoint.config);  // what --device cpu runs
  backend.set_state(checkpoint.state);
  for (std::int64_t i = 0; i < 3; ++i) {
    const Sample sample = data.pair(i);
    const SavedPrediction expected =
        make_saved_prediction(sample, backend.forward(make_batch({sample}, 0), false));
    const SavedPrediction saved = read_saved_prediction(file, i);
    // The same code on the same weights and pair in another process: the same values.
    EXPECT_EQ(saved.logits, expected.logits) << "pair " << i;
    EXPECT_EQ(saved.e_hat, expected.e_hat) << "pair " << i;
    EXPECT_EQ(saved.E, expected.E) << "pair " << i;
    EXPECT_EQ(saved.F, expected.F) << "pair " << i;
    EXPECT_EQ(saved.rows, sample.source_rows) << "pair " << i;
  }
}

TEST(EvalPredictions, EssentialModeSavesWhatTheNetworkComputed) { check_saved_predictions(false); }

TEST(EvalPredictions, FundamentalModeSavesWhatTheNetworkComputed) { check_saved_predictions(true); }

TEST(EvalPredictions, WithBaselineOnlyIsAUsageError) {
  Files f;
  const test::CliResult r = test::run_cli("eval " + f.data.str() + " --baseline-only "
                                          "--save-predictions " + f.predictions.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--save-predictions needs a model and --baseline-only runs none"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(f.predictions.str()));
}

}  // namespace
}  // namespace oanet
