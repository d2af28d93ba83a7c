// The shipped models (cmake/models.cmake: OANET_SHIPPED_MODELS in models/, docs/models.md): each
// loads, is at most 10 MB with finite weights, its config is its model card's (the default in
// essential mode, the other in fundamental mode), models/ holds no other checkpoint (`oanet match`
// takes the fundamental model from the default's folder), and on a real evaluation pair none
// trained on (Herz-Jesu 0000–0001, skipped without ../shared) each keeps more of the ground-truth
// inliers than it drops. Model v1 (models/training/v1/) still loads with its card's config.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "host/core/checkpoint.h"
#include "host/data/dataset.h"
#include "host/data/pairs_file.h"
#include "host/data/real_pair_dump.h"
#include "host/reference/cpu_backend.h"
#include "host/train/validation.h"
#include "tests/support/compare.h"
#include "tests/support/shipped_models.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

namespace fs = std::filesystem;

bool is_default(const std::string& path) { return path == test::default_model_path(); }

TEST(ShippedModels, EachLoadsWithTheConfigOfItsModelCard) {
  const std::vector<std::string> models = test::shipped_model_paths();
  ASSERT_EQ(models.size(), 2u);  // the essential default and the fundamental model
  ASSERT_EQ(std::count_if(models.begin(), models.end(), is_default), 1);
  for (const std::string& path : models) {
    SCOPED_TRACE(path);
    ASSERT_TRUE(fs::is_regular_file(path));
    EXPECT_LE(fs::file_size(path), 10u << 20);  // ≤ 10 MB
    const Checkpoint model = load_checkpoint(path);
    EXPECT_EQ(model.config.net_channels, 64);
    EXPECT_EQ(model.config.clusters, 64);
    EXPECT_EQ(model.config.net_depth, 12);
    EXPECT_EQ(model.config.iter_num, 1);
    EXPECT_EQ(model.config.side_channels, 2);  // ratio and mutual
    EXPECT_EQ(model.config.use_fundamental, !is_default(path));
    for (float w : model.state.parameters) ASSERT_TRUE(std::isfinite(w));
    for (float b : model.state.buffers) ASSERT_TRUE(std::isfinite(b));
  }
}

TEST(ShippedModels, TheModelsFolderHoldsNoOtherCheckpoint) {
  std::vector<std::string> found;
  for (const fs::directory_entry& e : fs::directory_iterator(OANET_MODELS_DIR))
    if (e.path().extension() == ".h5") found.push_back(e.path().string());
  std::vector<std::string> shipped = test::shipped_model_paths();
  std::sort(found.begin(), found.end());
  std::sort(shipped.begin(), shipped.end());
  EXPECT_EQ(found, shipped);
}

// Model v1, the default until 2026-12-25, kept by its path with its training record.
TEST(ModelV1, LoadsWithTheConfigOfItsModelCard) {
  const Checkpoint v1 =
      load_checkpoint(std::string(OANET_MODELS_DIR) + "/training/v1/oanet_strecha_small.h5");
  EXPECT_EQ(v1.config.net_channels, 64);
  EXPECT_EQ(v1.config.clusters, 64);
  EXPECT_EQ(v1.config.net_depth, 12);
  EXPECT_EQ(v1.config.iter_num, 1);
  EXPECT_EQ(v1.config.side_channels, 2);
  EXPECT_FALSE(v1.config.use_fundamental);  // a file of before the attribute: essential mode
  EXPECT_EQ(v1.global_step, 1100);          // stage 2's best validation
}

TEST(ShippedModelsShared, EachKeepsMoreTrueInliersThanItDropsOnAnUnseenPair) {
  const std::string folder = test::shared_path("data/herzjesu_p8");
  if (folder.empty()) GTEST_SKIP() << "../shared/data not present";
  std::vector<PairEntry> pairs = read_pairs_file(folder + "/pairs_with_gt.txt");
  pairs.resize(1);
  test::TempPath dump(".h5");
  write_real_dataset(pairs, folder + "/pairs_with_gt.txt", folder + "/images", dump.str(), {}, {});
  for (const std::string& path : test::shipped_model_paths()) {
    SCOPED_TRACE(path);
    const Checkpoint model = load_checkpoint(path);
    DataOptions options;
    options.use_ratio = 2;
    options.use_mutual = 2;
    options.use_fundamental = model.config.use_fundamental;
    const Sample pair = Dataset(dump.str(), options).pair(0);
    reference::CpuBackend backend(model.config);
    backend.set_state(model.state);
    const PairPrediction prediction = predict_pair(backend, pair);
    int kept = 0, dropped = 0;
    for (std::size_t i = 0; i < pair.ys.size(); ++i) {
      if (!(pair.ys[i] < 1e-4f)) continue;  // a ground-truth inlier (obj_geod_th)
      (prediction.logits[i] > 0 ? kept : dropped) += 1;
    }
    std::printf("  %s, Herz-Jesu 0000-0001: %d true inliers kept, %d dropped\n",
                fs::path(path).filename().c_str(), kept, dropped);
    EXPECT_GT(kept, dropped);
  }
}

}  // namespace
}  // namespace oanet
