// The host geometry and losses against the parity fixtures' float64 answers, from the fixtures'
// own logits: the eight-point e_hat of every stage (eval and train), and the per-stage
// classification loss, geometry loss, L2 loss, precision and recall.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "host/core/hdf5_file.h"
#include "host/geometry/eight_point.h"
#include "host/geometry/geometry_loss.h"
#include "host/geometry/weights.h"
#include "host/reference/classification_loss.h"
#include "tests/support/compare.h"

namespace oanet {
namespace {

// Per-sample max|a ∓ b| / max|b| with the sign chosen per sample (E is defined up to sign).
double e_hat_error(const std::vector<double>& ours, const std::vector<double>& reference) {
  double diff = 0, scale = 0;
  for (std::size_t b = 0; b < reference.size() / 9; ++b) {
    double minus = 0, plus = 0;
    for (int k = 0; k < 9; ++k) {
      minus = std::max(minus, std::abs(ours[9 * b + k] - reference[9 * b + k]));
      plus = std::max(plus, std::abs(ours[9 * b + k] + reference[9 * b + k]));
      scale = std::max(scale, std::abs(reference[9 * b + k]));
    }
    diff = std::max(diff, std::min(minus, plus));
  }
  return diff / scale;
}

void check_fixture(const std::string& path) {
  Hdf5File file(path, Hdf5File::Mode::kRead);
  const std::int64_t batch = file.read_attribute_int("/config", "batch");
  const std::int64_t points = file.read_attribute_int("/config", "points");
  const int stages = static_cast<int>(file.read_attribute_int("/config", "iter_num")) + 1;
  const double obj_geod_th = file.read_attribute_double("/config", "obj_geod_th");
  const double margin = file.read_attribute_double("/config", "geo_loss_margin");
  const double loss_classif = file.read_attribute_double("/config", "loss_classif");
  const double loss_essential = file.read_attribute_double("/config", "loss_essential");
  const std::vector<double> xs = file.read<double>("/inputs/xs", {batch, 1, points, 4}).data;
  const std::vector<double> ys = file.read<double>("/inputs/ys", {batch, points, 1}).data;
  const std::vector<double> Rs = file.read<double>("/inputs/Rs", {batch, 3, 3}).data;
  const std::vector<double> ts = file.read<double>("/inputs/ts", {batch, 3, 1}).data;
  const std::int64_t n_virtual = file.shape("/inputs/virtPts")[1];
  const std::vector<double> virt = file.read<double>("/inputs/virtPts").data;
  std::vector<double> e_gt(9 * batch);
  for (std::int64_t b = 0; b < batch; ++b)
    essential_from_pose(Rs.data() + 9 * b, ts.data() + 3 * b, e_gt.data() + 9 * b);

  for (const std::string mode : {"eval", "train"}) {
    for (int i = 0; i < stages; ++i) {
      const std::string stage = std::to_string(i);
      const std::vector<double> logits = file.read<double>("/" + mode + "/logits_" + stage).data;
      const std::vector<double> e_ref = file.read<double>("/" + mode + "/e_hat_" + stage).data;
      std::vector<double> w(batch * points), e_hat(9 * batch);
      relu_tanh(logits.data(), batch * points, w.data());
      for (std::int64_t b = 0; b < batch; ++b) {
        const EightPointSolution s =
            weighted_eight_point(xs.data() + b * points * 4, w.data() + b * points, points);
        EXPECT_EQ(s.status, EightPointStatus::kOk) << mode << " stage " << i << " sample " << b;
        for (int k = 0; k < 9; ++k) e_hat[9 * b + k] = s.e(k);
      }
      // Same float64 problem, solved in double: ~1e-13 observed (gaps ~1e-4 of λ8), held to
      // 1e-10, well inside the fixtures' 1e-7 criterion for double.
      EXPECT_LT(e_hat_error(e_hat, e_ref), 1e-10) << mode << " stage " << i;
      if (mode != "train") continue;
      // The losses are evaluated on the fixture's own e_hat and logits: exact double arithmetic,
      // so 1e-10 relative.
      const double classif =
          loss_classif * classification_loss(logits.data(), ys.data(), batch, points,
                                              obj_geod_th, nullptr);
      const double geo =
          loss_essential * geometry_loss(virt.data(), e_ref.data(), batch, n_virtual, margin,
                                         nullptr);
      const double l2 = essential_l2_loss(e_ref.data(), e_gt.data(), batch);
      const PrecisionRecall pr =
          precision_recall(logits.data(), ys.data(), batch, points, obj_geod_th);
      const auto expected = [&](const std::string& name) {
        return file.read_attribute_double("/train", name + "_" + stage);
      };
      EXPECT_NEAR(classif, expected("classif"), 1e-10 * expected("classif")) << "stage " << i;
      EXPECT_NEAR(geo, expected("geo"), 1e-10 * expected("geo")) << "stage " << i;
      EXPECT_NEAR(l2, expected("l2"), 1e-10 * expected("l2")) << "stage " << i;
      EXPECT_NEAR(pr.precision, expected("precision"), 1e-12) << "stage " << i;
      EXPECT_NEAR(pr.recall, expected("recall"), 1e-12) << "stage " << i;
      EXPECT_NEAR(classif + geo, expected("loss"), 1e-10 * expected("loss")) << "stage " << i;
    }
  }
}

TEST(FixtureGeometry, TinyFixtureEightPointAndLosses) {
  check_fixture(test::fixture_path("tiny_C32_K16_seed2_B2_N200.h5"));
}

TEST(FixtureGeometry, DefaultFixtureEightPointAndLosses) {
  const std::string path = test::shared_path("fixtures/oanet-parity/default_seed0_B2_N1000.h5");
  if (path.empty()) GTEST_SKIP() << "../shared/fixtures/oanet-parity is not present";
  check_fixture(path);
}

}  // namespace
}  // namespace oanet
