// `oanet colmap-verify` on a real COLMAP 3.8 database: five rendered views with known poses,
// COLMAP's SIFT and exhaustive matching (skipped without `colmap` on PATH), then the shipped model
// and a tiny checkpoint on the CPU reference. Checked: every pair gets a row, inliers are the
// pair's own matches in the stored column order (their keypoints satisfy the written F), E and
// the pose agree with the true relative pose, CALIBRATED/UNCALIBRATED follow the focal priors,
// existing rows are kept unless --overwrite, batched forwards equal single ones, a model whose
// side channels cannot be made is refused, a failure midway leaves the file byte for byte, and
// colmap mapper reconstructs every view from the result.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>

#include "host/colmap/colmap_database.h"
#include "host/eval/pose_error.h"
#include "tests/colmap/colmap_scene.h"
#include "tests/colmap/colmap_test_database.h"
#include "tests/support/cli_run.h"
#include "tests/support/shipped_models.h"
#include "tests/support/temp_path.h"
#include "tests/support/tiny_checkpoint.h"

namespace oanet::test {
namespace {

namespace fs = std::filesystem;

constexpr int kViews = 5;
const std::string kShippedModel = default_model_path();

// Sampson distance (COLMAP pixels) of x2ᵀ F x1.
double sampson(const Matrix3x3& F, cv::Point2f a, cv::Point2f b) {
  const double x1[3] = {a.x, a.y, 1}, x2[3] = {b.x, b.y, 1};
  double Fx1[3] = {0, 0, 0}, Ftx2[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      Fx1[r] += F[r * 3 + c] * x1[c];
      Ftx2[c] += F[r * 3 + c] * x2[r];
    }
  const double e = x2[0] * Fx1[0] + x2[1] * Fx1[1] + x2[2] * Fx1[2];
  return std::abs(e) /
         std::sqrt(Fx1[0] * Fx1[0] + Fx1[1] * Fx1[1] + Ftx2[0] * Ftx2[0] + Ftx2[1] * Ftx2[1]);
}

class ColmapVerify : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!colmap_on_path()) return;
    folder_ =
        (fs::temp_directory_path() / ("oanet_colmap_verify_" + std::to_string(getpid()))).string();
    scene_ = new RenderedScene(render_scene(folder_ + "/images", kViews, 400, 300));
    ready_ = colmap_features_and_matches(base(), folder_ + "/images", scene_, 600);
  }
  static void TearDownTestSuite() {
    if (!folder_.empty()) fs::remove_all(folder_);
    delete scene_;
  }
  void SetUp() override {
    if (!colmap_on_path()) GTEST_SKIP() << "colmap is not on PATH";
    ASSERT_TRUE(ready_) << "COLMAP failed: see the logs in " << folder_;
    fs::create_directories(dir_.str());
    fs::copy_file(base(), db());
  }

  static std::string base() { return folder_ + "/base.db"; }
  std::string db() const { return path("database.db"); }
  std::string path(const std::string& name) const { return dir_.str() + "/" + name; }
  static std::string images() { return folder_ + "/images"; }
  // On the CPU reference (--precision float): the pose bounds of check_rows were set on its
  // logits, and the fast CPU network's, equal to them within float rounding, move RANSAC's poses
  // to 1.13 degrees of rotation (1-2) and 4.29 of translation (1-3) against 1 and 4 (2026-12-25).
  CliResult verify(const std::string& extra, const std::string& model = kShippedModel) const {
    return run_cli("colmap-verify --database " + db() + " --image_path " + images() +
                   " --checkpoint " + model + " --device cpu --precision float --threads 2 " +
                   extra);
  }
  // x2 = R x1 + t of the scene's cameras named as images |a| and |b|.
  static void true_pose(const std::string& a, const std::string& b, std::array<double, 9>& R,
                        std::array<double, 3>& t) {
    std::size_t i = 0, j = 0;
    for (std::size_t k = 0; k < scene_->names.size(); ++k) {
      if (scene_->names[k] == a) i = k;
      if (scene_->names[k] == b) j = k;
    }
    const cv::Matx33d R1(scene_->R[i].data()), R2(scene_->R[j].data());
    const cv::Matx33d Rr = R2 * R1.t();
    const cv::Vec3d tr = cv::Vec3d(scene_->t[j].data()) - Rr * cv::Vec3d(scene_->t[i].data());
    for (int k = 0; k < 9; ++k) R[static_cast<std::size_t>(k)] = Rr.val[k];
    t = {tr[0], tr[1], tr[2]};
  }

  // Every row: the pair's own matches as inliers, in the stored columns (F holds them), a
  // config that follows the priors. Returns the number of verified rows.
  int check_rows(TwoViewConfig expected, double max_pose_error_deg) const {
    const ColmapDatabase d(db(), ColmapDatabase::Access::kReadOnly);
    int verified = 0;
    for (const MatchedPair& p : d.matched_pairs()) {
      SCOPED_TRACE(std::to_string(p.image_id1) + "-" + std::to_string(p.image_id2));
      const std::optional<TwoViewGeometry> g = d.two_view_geometry(p.image_id1, p.image_id2);
      if (!g) {
        ADD_FAILURE() << "no row";
        continue;
      }
      if (g->config == TwoViewConfig::kUndefined) {
        EXPECT_TRUE(g->inliers.empty());
        continue;
      }
      ++verified;
      EXPECT_EQ(g->config, expected);
      EXPECT_GE(g->inliers.size(), 15u);
      const FeatureMatches m = d.matches(p.image_id1, p.image_id2);
      const std::set<std::array<std::uint32_t, 2>> all(m.begin(), m.end());
      const std::vector<cv::Point2f> k1 = d.keypoints(p.image_id1), k2 = d.keypoints(p.image_id2);
      std::vector<double> errors;
      for (const auto& i : g->inliers) {
        EXPECT_TRUE(all.count(i)) << i[0] << " " << i[1];
        errors.push_back(sampson(*g->F, k1[i[0]], k2[i[1]]));
      }
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      EXPECT_LT(errors[errors.size() / 2], 2.0);  // px: the columns are the right way round
      EXPECT_EQ(g->E.has_value(), expected == TwoViewConfig::kCalibrated);
      EXPECT_EQ(g->qvec.has_value(), expected == TwoViewConfig::kCalibrated);
      if (expected != TwoViewConfig::kCalibrated) continue;
      std::array<double, 9> R;
      std::array<double, 3> t;
      true_pose(d.image(p.image_id1).name, d.image(p.image_id2).name, R, t);
      if (!g->qvec || !g->tvec) {
        ADD_FAILURE() << "no pose";
        continue;
      }
      const std::array<double, 9> Rq = rotation_from_quaternion(*g->qvec);
      const PoseError e = pose_error(R, t, Rq, *g->tvec);
      EXPECT_LT(e.rotation * 180 / std::numbers::pi, max_pose_error_deg);
      EXPECT_LT(e.translation * 180 / std::numbers::pi, 4 * max_pose_error_deg);
    }
    return verified;
  }

  TempPath dir_{""};  // the test's folder
  static inline std::string folder_;
  static inline RenderedScene* scene_ = nullptr;
  static inline bool ready_ = false;
};

TEST_F(ColmapVerify, WritesEveryPairWithTheShippedModel) {
  RawDatabase(db()).exec("DELETE FROM two_view_geometries");
  const CliResult r = verify("--ransac");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pairs/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("10 matched pairs"), std::string::npos) << r.output;
  EXPECT_GE(check_rows(TwoViewConfig::kCalibrated, 1.0), 8);
  RawDatabase raw(db());
  EXPECT_EQ(raw.count("SELECT count(*) FROM two_view_geometries"), 10);
  EXPECT_EQ(raw.count("SELECT count(*) FROM two_view_geometries WHERE H IS NOT NULL"), 0);
  // Without --ransac: the network's own inliers, still the pair's matches in the right columns.
  raw.exec("DELETE FROM two_view_geometries");
  const CliResult plain = verify("");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_GE(check_rows(TwoViewConfig::kCalibrated, 10.0), 8);
}

TEST_F(ColmapVerify, CamerasWithoutAFocalPriorGetFOnly) {
  RawDatabase raw(db());
  raw.exec("DELETE FROM two_view_geometries; UPDATE cameras SET prior_focal_length = 0");
  const CliResult r = verify("--ransac");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(0 CALIBRATED"), std::string::npos) << r.output;
  EXPECT_GE(check_rows(TwoViewConfig::kUncalibrated, 0), 8);
  EXPECT_EQ(raw.count("SELECT count(*) FROM two_view_geometries WHERE E IS NOT NULL OR qvec "
                      "IS NOT NULL"),
            0);
}

// COLMAP's matcher wrote a row for every pair (with H): those are kept unless --overwrite.
TEST_F(ColmapVerify, ExistingRowsAreKeptUnlessOverwrite) {
  RawDatabase raw(db());
  const auto colmap_rows = [&] {
    return raw.count("SELECT count(*) FROM two_view_geometries WHERE H IS NOT NULL");
  };
  const std::int64_t colmap_written = colmap_rows();
  ASSERT_GT(colmap_written, 5);
  raw.exec(
      "DELETE FROM two_view_geometries WHERE pair_id IN (SELECT pair_id FROM "
      "two_view_geometries WHERE H IS NOT NULL ORDER BY pair_id LIMIT 2)");
  CliResult r = verify("");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("8 kept"), std::string::npos) << r.output;
  EXPECT_EQ(colmap_rows(), colmap_written - 2);  // COLMAP's untouched
  EXPECT_EQ(raw.count("SELECT count(*) FROM two_view_geometries"), 10);
  r = verify("--overwrite");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 kept"), std::string::npos) << r.output;
  EXPECT_EQ(colmap_rows(), 0);  // every row is now this tool's (it writes no H)
  EXPECT_EQ(raw.count("SELECT count(*) FROM two_view_geometries"), 10);
}

// Two pairs with the same matches share a forward (--batch 2) and get exactly the rows they get
// one by one.
TEST_F(ColmapVerify, BatchedForwardsEqualSingleOnes) {
  const std::string model = path("tiny.h5");
  write_tiny_checkpoint(model, 2, 2, 2);
  RawDatabase raw(db());
  raw.exec(
      "DELETE FROM two_view_geometries;"
      "INSERT INTO images (image_id, name, camera_id) SELECT 9, 'twin.png', camera_id FROM "
      "images WHERE image_id = 2;"
      "INSERT INTO keypoints SELECT 9, rows, cols, data FROM keypoints WHERE image_id = 2;"
      "INSERT INTO descriptors SELECT 9, rows, cols, data FROM descriptors WHERE image_id = 2;"
      "INSERT INTO matches SELECT " +
      std::to_string(colmap_pair_id(1, 9)) +
      ", rows, cols, data FROM matches WHERE pair_id = " + std::to_string(colmap_pair_id(1, 2)));
  // (pairs through the network, forwards) from the summary.
  const auto run = [&](int batch) {
    const CliResult r =
        run_cli("colmap-verify --database " + db() + " --checkpoint " + model +
                " --device cpu --overwrite --min-inliers 0 --batch " + std::to_string(batch));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    long long pairs = -1, forwards = -1;
    const std::size_t at = r.output.find("network: ");
    if (at != std::string::npos)
      std::sscanf(r.output.c_str() + at, "network: %lld pairs in %lld forwards", &pairs, &forwards);
    return std::pair{pairs, forwards};
  };
  const auto [pairs, forwards] = run(1);
  EXPECT_GE(pairs, 2);
  EXPECT_EQ(forwards, pairs);
  const ColmapDatabase d(db(), ColmapDatabase::Access::kReadOnly);
  const TwoViewGeometry single = *d.two_view_geometry(1, 2);
  const TwoViewGeometry single_twin = *d.two_view_geometry(1, 9);
  const auto [batched_pairs, batched_forwards] = run(2);
  EXPECT_EQ(batched_pairs, pairs);
  EXPECT_LE(batched_forwards, pairs - 1);  // the twins at least share one
  const TwoViewGeometry batched = *d.two_view_geometry(1, 2);
  const TwoViewGeometry batched_twin = *d.two_view_geometry(1, 9);
  for (const TwoViewGeometry* g : {&single_twin, &batched, &batched_twin}) {
    EXPECT_EQ(g->inliers, single.inliers);
    EXPECT_EQ(g->config, single.config);
    EXPECT_EQ(g->F, single.F);
  }
}

TEST_F(ColmapVerify, AModelWhoseSideChannelsCannotBeMadeIsRefused) {
  RawDatabase raw(db());
  raw.exec("DELETE FROM two_view_geometries; DELETE FROM descriptors WHERE image_id = 3");
  const std::string before = database_rows(db());
  const CliResult r = verify("");  // the shipped model: ratio and mutual
  EXPECT_EQ(r.exit_code, 3) << r.output;
  const std::string name = ColmapDatabase(db(), ColmapDatabase::Access::kReadOnly).image(3).name;
  for (const std::string& part : {name, std::string("image_id 3"), std::string("no descriptors"),
                                  std::string("the ratio and the mutual")})
    EXPECT_NE(r.output.find(part), std::string::npos) << part << "\n" << r.output;
  EXPECT_TRUE(database_rows(db()) == before);
  // A model without side channels needs no descriptors.
  const std::string model = path("tiny.h5");
  write_tiny_checkpoint(model, 0, 0, 0);
  const CliResult tiny = verify("--min-inliers 0", model);
  EXPECT_EQ(tiny.exit_code, 0) << tiny.output;
  EXPECT_EQ(raw.count("SELECT count(*) FROM two_view_geometries"), 10) << tiny.output;
}

// The database itself refuses the fourth row (a trigger, as a full disk would): the three
// written before are rolled back with the rest. COLMAP's databases are in WAL mode; with no
// connection left open the log is checkpointed into the file, which is then the same byte for
// byte, and so is every row. (The test opens the file itself only while it holds no connection:
// closing any descriptor of the file drops the process's SQLite locks.)
TEST_F(ColmapVerify, AFailureMidwayLeavesTheDatabaseAsItWas) {
  RawDatabase(db()).exec(
      "DELETE FROM two_view_geometries;"
      "CREATE TRIGGER injected_failure BEFORE INSERT ON two_view_geometries WHEN (SELECT "
      "count(*) FROM two_view_geometries) >= 3 BEGIN SELECT RAISE(ABORT, 'injected failure'); "
      "END;");
  const std::string bytes = file_bytes(db()), rows = database_rows(db());
  const CliResult r = verify("");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  // The trigger raises only once 3 rows are in the table: rows were written before the failure.
  // (The progress bar is throttled by time, so its "3/10" may never be printed.)
  EXPECT_NE(r.output.find("injected failure"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(db() + "-wal"));
  EXPECT_TRUE(file_bytes(db()) == bytes);
  EXPECT_TRUE(database_rows(db()) == rows);
  // Without the trigger the same run writes every pair.
  RawDatabase(db()).exec("DROP TRIGGER injected_failure");
  const CliResult again = verify("");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(RawDatabase(db()).count("SELECT count(*) FROM two_view_geometries"), 10);
}

TEST_F(ColmapVerify, BadInputsAreNamed) {
  CliResult r = run_cli("colmap-verify --database " + path("none.db"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  r = run_cli("colmap-verify --database " + db() + " --image_path " + path("none"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("not a folder"), std::string::npos) << r.output;
  fs::create_directories(path("other"));
  r = run_cli("colmap-verify --database " + db() + " --image_path " + path("other"));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("is not in --image_path"), std::string::npos) << r.output;
  r = run_cli("colmap-verify");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_cli("colmap-verify --database " + db() + " --batch 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// colmap mapper reconstructs every view from the verified database.
TEST_F(ColmapVerify, MapperReconstructsFromTheResult) {
  const CliResult r = verify("--overwrite --ransac");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string sparse = path("sparse");
  fs::create_directories(sparse);
  ASSERT_TRUE(run_colmap("mapper --database_path " + db() + " --image_path " + images() +
                             " --output_path " + sparse + " --Mapper.num_threads 2",
                         sparse + ".log"))
      << file_bytes(sparse + ".log");
  ASSERT_TRUE(run_colmap("model_analyzer --path " + sparse + "/0", sparse + ".analysis"));
  const std::string analysis = file_bytes(sparse + ".analysis");
  EXPECT_NE(analysis.find("Registered images: " + std::to_string(kViews)), std::string::npos)
      << analysis;
}

}  // namespace
}  // namespace oanet::test
