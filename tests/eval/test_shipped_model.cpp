// The shipped model (models/oanet_strecha_small.h5, docs/models.md): it loads, its config is the
// model card's, and on a real evaluation pair it never trained on (Herz-Jesu 0000–0001, skipped
// without ../shared) it keeps more of the ground-truth inliers than it drops.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/dataset.h"
#include "host/data/pairs_file.h"
#include "host/data/real_pair_dump.h"
#include "host/reference/cpu_backend.h"
#include "host/train/validation.h"
#include "tests/support/compare.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

const std::string kShippedModel = std::string(OANET_MODELS_DIR) + "/oanet_strecha_small.h5";

TEST(ShippedModel, LoadsWithTheConfigOfTheModelCard) {
  ASSERT_TRUE(std::filesystem::exists(kShippedModel)) << kShippedModel;
  EXPECT_LE(std::filesystem::file_size(kShippedModel), 10u << 20);  // ≤ 10 MB
  const Checkpoint model = load_checkpoint(kShippedModel);
  EXPECT_EQ(model.config.net_channels, 64);
  EXPECT_EQ(model.config.clusters, 64);
  EXPECT_EQ(model.config.net_depth, 12);
  EXPECT_EQ(model.config.iter_num, 1);
  EXPECT_EQ(model.config.side_channels, 2);  // ratio and mutual
  for (float w : model.state.parameters) ASSERT_TRUE(std::isfinite(w));
}

TEST(ShippedModelShared, KeepsMoreTrueInliersThanItDropsOnAnUnseenPair) {
  const std::string folder = test::shared_path("data/herzjesu_p8");
  if (folder.empty()) GTEST_SKIP() << "../shared/data not present";
  std::vector<PairEntry> pairs = read_pairs_file(folder + "/pairs_with_gt.txt");
  pairs.resize(1);
  test::TempPath dump(".h5");
  write_real_dataset(pairs, folder + "/pairs_with_gt.txt", folder + "/images", dump.str(), {}, {});
  DataOptions side_channels;
  side_channels.use_ratio = 2;
  side_channels.use_mutual = 2;
  const Sample pair = Dataset(dump.str(), side_channels).pair(0);

  const Checkpoint model = load_checkpoint(kShippedModel);
  reference::CpuBackend backend(model.config);
  backend.set_state(model.state);
  const PairPrediction prediction = predict_pair(backend, pair);
  int kept = 0, dropped = 0;
  for (std::size_t i = 0; i < pair.ys.size(); ++i) {
    if (!(pair.ys[i] < 1e-4f)) continue;  // a ground-truth inlier (obj_geod_th)
    (prediction.logits[i] > 0 ? kept : dropped) += 1;
  }
  std::printf("  Herz-Jesu 0000-0001: %d true inliers kept, %d dropped\n", kept, dropped);
  EXPECT_GT(kept, dropped);
}

}  // namespace
}  // namespace oanet
