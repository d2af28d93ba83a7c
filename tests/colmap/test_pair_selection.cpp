// Pair selection from a reconstruction: co-visibility counted from the tracks, the rotation and
// overlap ranges, the per-image cap (best pairs first), a deterministic order, checked options.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "host/colmap/pair_selection.h"
#include "tests/colmap/synthetic_model.h"
#include "tests/support/expect_error.h"

namespace oanet {
namespace {

const Camera kCamera{CameraModel::kSimpleRadial, 640, 480, {500, 320, 240, -0.05}};

// 7 images 12° apart: neighbours share many points, the ends few or none.
Reconstruction line_of_views() { return test::synthetic_reconstruction(kCamera, 7, 12, 800); }

std::int64_t brute_force_shared(const ColmapImage& a, const ColmapImage& b) {
  std::set<std::int64_t> in_a;
  for (std::int64_t p : a.point3D_ids)
    if (p != kNoPoint3D) in_a.insert(p);
  std::int64_t n = 0;
  for (std::int64_t p : std::set<std::int64_t>(b.point3D_ids.begin(), b.point3D_ids.end()))
    n += p != kNoPoint3D && in_a.count(p);
  return n;
}

std::int64_t observed(const ColmapImage& a) {
  return std::count_if(a.point3D_ids.begin(), a.point3D_ids.end(),
                       [](std::int64_t p) { return p != kNoPoint3D; });
}

TEST(PairSelection, CountsSharedPointsAndMeasuresRotationAndOverlap) {
  const Reconstruction m = line_of_views();
  PairSelectionOptions o;
  o.min_shared_points = 1;
  o.max_rotation_deg = 180;
  const std::vector<SelectedPair> all = select_pairs(m, o);
  ASSERT_GE(all.size(), 15u);
  for (const SelectedPair& p : all) {
    const ColmapImage& a = m.images.at(p.image0);
    const ColmapImage& b = m.images.at(p.image1);
    EXPECT_LT(p.image0, p.image1);
    EXPECT_EQ(p.shared_points, brute_force_shared(a, b));
    EXPECT_DOUBLE_EQ(p.overlap, static_cast<double>(p.shared_points) /
                                    static_cast<double>(std::min(observed(a), observed(b))));
    EXPECT_NEAR(p.rotation_deg, rotation_angle_deg(b.R * a.R.transpose()), 1e-12);
    EXPECT_NEAR(p.rotation_deg, 12.0 * (p.image1 - p.image0), 1e-9);  // turns about one axis
  }
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return std::tie(x.image0, x.image1) < std::tie(y.image0, y.image1);
  }));
  EXPECT_NEAR(rotation_angle_deg(Eigen::Matrix3d::Identity()), 0, 1e-12);
  const Eigen::Matrix3d half_turn = Eigen::Vector3d(1, -1, -1).asDiagonal();  // 180° about x
  EXPECT_NEAR(rotation_angle_deg(half_turn), 180, 1e-12);
}

TEST(PairSelection, EveryRuleRemovesWhatItShould) {
  const Reconstruction m = line_of_views();
  PairSelectionOptions o;
  o.min_shared_points = 1;
  o.max_rotation_deg = 180;
  const std::vector<SelectedPair> all = select_pairs(m, o);
  auto expect_exactly = [&](const PairSelectionOptions& rule, auto keep) {
    std::vector<SelectedPair> want;
    std::copy_if(all.begin(), all.end(), std::back_inserter(want), keep);
    const std::vector<SelectedPair> got = select_pairs(m, rule);
    ASSERT_EQ(got.size(), want.size());
    ASSERT_LT(got.size(), all.size());  // the rule removed something
    ASSERT_GT(got.size(), 0u);
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].image0, want[i].image0);
      EXPECT_EQ(got[i].image1, want[i].image1);
    }
  };
  PairSelectionOptions r = o;
  r.min_shared_points = 150;
  expect_exactly(r, [](const SelectedPair& p) { return p.shared_points >= 150; });
  r = o;
  r.min_rotation_deg = 20;
  r.max_rotation_deg = 40;
  expect_exactly(
      r, [](const SelectedPair& p) { return p.rotation_deg >= 20 && p.rotation_deg <= 40; });
  r = o;
  r.min_overlap = 0.3;
  r.max_overlap = 0.9;
  expect_exactly(r, [](const SelectedPair& p) { return p.overlap >= 0.3 && p.overlap <= 0.9; });
}

TEST(PairSelection, TheCapKeepsTheBestPairsOfEachImage) {
  const Reconstruction m = line_of_views();
  PairSelectionOptions o;
  o.min_shared_points = 1;
  o.max_rotation_deg = 180;
  const std::vector<SelectedPair> all = select_pairs(m, o);
  o.max_pairs_per_image = 2;
  const std::vector<SelectedPair> capped = select_pairs(m, o);
  std::map<std::uint32_t, int> count;
  for (const SelectedPair& p : capped) {
    ++count[p.image0];
    ++count[p.image1];
  }
  for (const auto& [id, n] : count) EXPECT_LE(n, 2) << "image " << id;
  ASSERT_GE(capped.size(), 5u);
  // The pair with the most shared points of all is always kept; along the line every image's best
  // pairs are its neighbours, so the chain of neighbours is kept, and at most the two ends,
  // with one pair each, get one more.
  const auto best = std::max_element(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return x.shared_points < y.shared_points;
  });
  EXPECT_TRUE(std::any_of(capped.begin(), capped.end(), [&](const SelectedPair& p) {
    return p.image0 == best->image0 && p.image1 == best->image1;
  }));
  for (std::uint32_t i = 1; i < 7; ++i)
    EXPECT_TRUE(std::any_of(capped.begin(), capped.end(), [&](const SelectedPair& p) {
      return p.image0 == i && p.image1 == i + 1;
    })) << i;
  EXPECT_LE(capped.size(), 7u);
  // Deterministic: the same again, in the same order.
  const std::vector<SelectedPair> again = select_pairs(m, o);
  ASSERT_EQ(again.size(), capped.size());
  for (std::size_t i = 0; i < again.size(); ++i) {
    EXPECT_EQ(again[i].image0, capped[i].image0);
    EXPECT_EQ(again[i].image1, capped[i].image1);
  }
}

TEST(PairSelectionBadInput, InconsistentOptionsAreNamed) {
  const Reconstruction m = line_of_views();
  PairSelectionOptions o;
  o.min_rotation_deg = 50;
  o.max_rotation_deg = 10;
  test::expect_error_naming([&] { select_pairs(m, o); }, {"rotation range [50, 10]"});
  o = {};
  o.max_overlap = 1.5;
  EXPECT_NE(why_not_pair_selection(o).find("overlap range"), std::string::npos);
  o = {};
  o.min_shared_points = 0;
  EXPECT_NE(why_not_pair_selection(o).find("shared points"), std::string::npos);
  o = {};
  o.max_pairs_per_image = -1;
  EXPECT_NE(why_not_pair_selection(o).find("cap"), std::string::npos);
  o = {};
  o.min_overlap = std::nan("");
  EXPECT_FALSE(why_not_pair_selection(o).empty());
  EXPECT_EQ(why_not_pair_selection(PairSelectionOptions{}), "");
}

}  // namespace
}  // namespace oanet
