// Many pairs at once (host/match/collection_matching.h): every image extracted once, the network
// batched over pairs of the same N, and each pair's result that of matching it alone
// (match_images), exactly on the CPU reference and within the float rule on Vulkan; pairs
// without K go to the fundamental-mode model where there is one.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "host/match/collection_matching.h"
#include "host/reference/cpu_backend.h"
#include "host/train/parameter_init.h"
#include "layers/vulkan_backend.h"
#include "tests/support/synthetic_views.h"
#include "tests/support/temp_path.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

constexpr int kW = 240, kH = 180;

ModelConfig tiny_config(bool fundamental = false) {
  ModelConfig c;
  c.net_channels = 8;
  c.clusters = 4;
  c.net_depth = 4;
  c.use_fundamental = fundamental;
  return c;
}

std::unique_ptr<ModelBackend> cpu_model(bool fundamental = false) {
  auto b = std::make_unique<reference::CpuBackend>(tiny_config(fundamental));
  b->set_state(initial_model_state(b->config(), 5));
  return b;
}

class CollectionMatching : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.str());
    const SyntheticViews v = synthetic_views(kW, kH, 1), w = synthetic_views(kW, kH, 2);
    K_ = make_intrinsics(v.fx, v.fy, v.cx, v.cy, "test");
    for (const auto& [name, image] : {std::pair("a", v.image0), std::pair("b", v.image1),
                                      std::pair("c", w.image0), std::pair("d", w.image1)})
      ASSERT_TRUE(cv::imwrite(path(name), image));
    settings_.sift.features = 300;
  }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name + ".png"; }
  // Every pair of a, b, c, d, with K for those of |calibrated|.
  std::vector<CollectionPair> pairs(bool calibrated = true) const {
    std::vector<CollectionPair> out;
    const char* names[] = {"a", "b", "c", "d"};
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        CollectionPair p{path(names[i]), path(names[j]), std::nullopt,
                         std::string(names[i]) + names[j]};
        if (calibrated || i == 0) p.given = CameraPair{K_, K_};
        out.push_back(p);
      }
    return out;
  }
  std::vector<PairOutcome> run(const std::vector<CollectionPair>& list,
                               const std::vector<CollectionModel>& models, int batch, int threads,
                               CollectionStats* stats = nullptr) const {
    CollectionOptions o;
    o.settings = settings_;
    o.batch = batch;
    o.threads = threads;
    std::vector<PairOutcome> out;
    const CollectionStats s = match_collection(list, models, o, [&](PairOutcome&& r) {
      EXPECT_EQ(r.index, out.size()) << "delivered out of order";
      out.push_back(std::move(r));
    });
    if (stats) *stats = s;
    return out;
  }

  TempPath dir_{""};
  Intrinsics K_{};
  MatchSettings settings_;
};

void expect_same(const MatchResult& a, const MatchResult& b, double tolerance, const char* what) {
  ASSERT_EQ(a.used, b.used) << what;
  ASSERT_EQ(a.logits.size(), b.logits.size()) << what;
  for (std::size_t i = 0; i < a.logits.size(); ++i)
    ASSERT_NEAR(a.logits[i], b.logits[i], tolerance * std::max(1.0, std::abs(b.logits[i])))
        << what << ", match " << i;
  if (tolerance == 0) {
    EXPECT_EQ(a.F, b.F) << what;
    EXPECT_EQ(a.inlier, b.inlier) << what;
  }
}

TEST_F(CollectionMatching, BatchedResultsEqualEachPairMatchedAlone) {
  const auto model = cpu_model();
  const std::vector<CollectionModel> models = {{model.get(), DataOptions{}}};
  const std::vector<CollectionPair> list = pairs();
  CollectionStats batched_stats;
  const std::vector<PairOutcome> single = run(list, models, 1, 1);
  const std::vector<PairOutcome> batched = run(list, models, 4, 3, &batched_stats);
  ASSERT_EQ(single.size(), 6u);
  ASSERT_EQ(batched.size(), 6u);
  // a with b, c, d share a's N: one batch of three at least.
  EXPECT_LT(batched_stats.batches, 6);
  EXPECT_EQ(batched_stats.pairs_run, 6);
  for (const auto& [file, count] : batched_stats.cache.extractions)
    EXPECT_EQ(count, 1) << file << " was extracted more than once";
  EXPECT_EQ(batched_stats.cache.extractions.size(), 4u);
  for (std::size_t i = 0; i < list.size(); ++i) {
    ASSERT_TRUE(single[i].result && batched[i].result) << list[i].where;
    expect_same(*batched[i].result, *single[i].result, 0, list[i].where.c_str());
    // …and the one-pair path of `oanet match a b`.
    const MatchResult alone = match_images(*model, cv::imread(list[i].path0),
                                           cv::imread(list[i].path1), list[i].given, settings_,
                                           list[i].path0, list[i].path1);
    expect_same(*batched[i].result, alone, 0, list[i].where.c_str());
    EXPECT_EQ(batched[i].k0.source, KSource::kGiven);
  }
}

TEST_F(CollectionMatching, PairsWithoutKRunTheFundamentalModel) {
  const auto essential = cpu_model(), fundamental = cpu_model(true);
  const std::vector<PairOutcome> out =
      run(pairs(false), {{essential.get(), DataOptions{}}, {fundamental.get(), DataOptions{}}}, 4,
          2);
  ASSERT_EQ(out.size(), 6u);
  for (const PairOutcome& o : out) {
    ASSERT_TRUE(o.result);
    const bool given = o.k0.source == KSource::kGiven;
    EXPECT_EQ(given, o.index < 3) << o.index;  // the pairs of a have K
    EXPECT_EQ(o.model, given ? 0u : 1u) << o.index;
    EXPECT_EQ(o.result->fundamental, !given) << o.index;
    EXPECT_EQ(o.result->calibrated, given) << o.index;
  }
  // Without a fundamental-mode model: the prior.
  const std::vector<PairOutcome> prior = run(pairs(false), {{essential.get(), DataOptions{}}}, 4, 2);
  EXPECT_EQ(prior[5].k0.source, KSource::kPrior);
  EXPECT_TRUE(prior[5].result->calibrated);
}

TEST_F(CollectionMatching, ABlankImageSkipsItsPairsAndAMissingOneStopsTheRun) {
  ASSERT_TRUE(cv::imwrite(path("b"), cv::Mat(kH, kW, CV_8UC3, cv::Scalar(128, 128, 128))));
  const auto model = cpu_model();
  const std::vector<PairOutcome> out = run(pairs(), {{model.get(), DataOptions{}}}, 2, 2);
  for (const PairOutcome& o : out) {
    const bool with_b = o.index == 0 || o.index == 3 || o.index == 4;
    EXPECT_EQ(!o.result, with_b) << o.index;
    if (with_b) {
      EXPECT_NE(o.skipped.find("keypoints"), std::string::npos) << o.skipped;
    }
  }
  std::filesystem::remove(path("c"));
  try {
    run(pairs(), {{model.get(), DataOptions{}}}, 2, 2);
    ADD_FAILURE() << "a missing image did not stop the run";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ac: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("c.png"), std::string::npos) << e.what();
  }
}

// Vulkan: a batch sums in another order than B = 1 (its per-(b, c) norm kernels), so the logits
// agree within the float rule of the parity tests (1e-4 relative) instead of bit for bit.
TEST_F(CollectionMatching, BatchedVulkanResultsAgreeWithPerPairOnes) {
  std::string why;
  rt::Context* context = vulkan_context_if_any(why);
  if (!context) GTEST_SKIP() << "no Vulkan device: " << why;
  layers::VulkanBackend model(tiny_config(), *context);
  model.set_state(initial_model_state(model.config(), 5));
  const std::vector<CollectionModel> models = {{&model, DataOptions{}}};
  CollectionStats stats;
  const std::vector<PairOutcome> single = run(pairs(), models, 1, 2);
  const std::vector<PairOutcome> batched = run(pairs(), models, 4, 2, &stats);
  EXPECT_LT(stats.batches, 6);
  for (std::size_t i = 0; i < single.size(); ++i)
    expect_same(*batched[i].result, *single[i].result, 1e-4, pairs()[i].where.c_str());
  expect_no_validation_messages(*context);
}

}  // namespace
}  // namespace oanet::test
