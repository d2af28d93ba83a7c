// ColmapDatabase on databases written in the test with COLMAP 3.8's schema: every table read back
// as stored, pair ids, swapped ids, the two-view geometries written in one transaction (kept,
// replaced, rolled back byte for byte), and every untrusted blob refused naming the database,
// the table, the row and the column.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "host/colmap/colmap_database.h"
#include "tests/colmap/colmap_test_database.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

// Three images: 1 and 2 share a SIMPLE_RADIAL camera with a focal prior, 3 has a PINHOLE one
// without. Keypoints of all three widths COLMAP writes (6: affine, 2: position, 4: similarity).
class ColmapDatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    RawDatabase raw(path());
    raw.exec(kColmap38Schema);
    raw.exec("BEGIN");  // one commit: one fsync
    raw.add_camera(1, 2, 640, 480, {500, 320, 240, 0.01}, true);
    raw.add_camera(2, 1, 320, 240, {300, 310, 160, 120}, false);
    raw.add_image(1, "a.png", 1);
    raw.add_image(2, "b.png", 1);
    raw.add_image(3, "sub/c.png", 2);
    add_keypoints(raw, 1, 4, 6);
    add_keypoints(raw, 2, 3, 2);
    add_keypoints(raw, 3, 5, 4);
    for (const auto& [id, rows] : {std::pair{1, 4}, {2, 3}, {3, 5}}) {
      std::vector<std::uint8_t> d(static_cast<std::size_t>(rows) * 128);
      for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(i * 7 + id);
      raw.add_blob_row("descriptors", id, rows, 128, d);
    }
    raw.add_blob_row("matches", colmap_pair_id(1, 2), 3, 2,
                     bytes_of(std::vector<std::uint32_t>{0, 2, 1, 0, 3, 1}));
    raw.add_blob_row("matches", colmap_pair_id(1, 3), 2, 2,
                     bytes_of(std::vector<std::uint32_t>{2, 4, 3, 0}));
    raw.add_blob_row("matches", colmap_pair_id(2, 3), 0, 2, {});
    raw.exec("COMMIT");
  }

  // Keypoint i of image |id| at (10·id + i + 0.5, 100 + i + 0.25), the other columns 7.
  static void add_keypoints(RawDatabase& raw, int id, int rows, int cols) {
    std::vector<float> k;
    for (int i = 0; i < rows; ++i) {
      k.push_back(10.f * id + i + 0.5f);
      k.push_back(100.f + i + 0.25f);
      for (int c = 2; c < cols; ++c) k.push_back(7);
    }
    raw.add_blob_row("keypoints", id, rows, cols, bytes_of(k));
  }

  std::string path() const { return dir_.str(); }
  TempPath dir_{".db"};
};

TEST(ColmapPairId, IsColmapsEncodingInEitherOrder) {
  EXPECT_EQ(colmap_pair_id(1, 2), 2147483649);
  EXPECT_EQ(colmap_pair_id(2, 1), 2147483649);
  EXPECT_EQ(colmap_pair_id(2, 5), 4294967299);  // as COLMAP 3.8 stored the pair (2, 5)
  EXPECT_EQ(colmap_image_ids(4294967299, "here"), (std::array<std::int64_t, 2>{2, 5}));
  EXPECT_EQ(colmap_image_ids(colmap_pair_id(0, 2147483646), "here"),
            (std::array<std::int64_t, 2>{0, 2147483646}));
  expect_error_naming([] { colmap_pair_id(3, 3); }, {"3 and 3"});
  expect_error_naming([] { colmap_pair_id(-1, 3); }, {"-1"});
  expect_error_naming([] { colmap_pair_id(1, 2147483647); }, {"2147483647"});
  // id1 ≥ id2 is no pair COLMAP writes.
  expect_error_naming([] { colmap_image_ids(2147483647 * std::int64_t{3} + 2, "row 9"); },
                      {"row 9", "pair_id"});
  expect_error_naming([] { colmap_image_ids(-5, "row 9"); }, {"row 9"});
}

TEST_F(ColmapDatabaseTest, ReadsEveryTableAsStored) {
  const ColmapDatabase db(path(), ColmapDatabase::Access::kReadOnly);
  ASSERT_EQ(db.images().size(), 3u);
  EXPECT_EQ(db.image(3).name, "sub/c.png");
  EXPECT_EQ(db.image(3).camera_id, 2);
  const DatabaseCamera& c1 = db.camera_of(2);
  EXPECT_EQ(c1.camera_id, 1);
  EXPECT_EQ(c1.camera.model, CameraModel::kSimpleRadial);
  EXPECT_EQ(c1.camera.width, 640);
  EXPECT_EQ(c1.camera.params, (std::vector<double>{500, 320, 240, 0.01}));
  EXPECT_TRUE(c1.prior_focal_length);
  EXPECT_EQ(db.camera_of(3).camera.model, CameraModel::kPinhole);
  EXPECT_FALSE(db.camera_of(3).prior_focal_length);

  for (const auto& [id, rows] : {std::pair{1, 4}, {2, 3}, {3, 5}}) {
    const std::vector<cv::Point2f> k = db.keypoints(id);
    ASSERT_EQ(k.size(), static_cast<std::size_t>(rows));
    EXPECT_EQ(db.keypoint_count(id), rows);
    for (int i = 0; i < rows; ++i) {  // COLMAP's pixels, not converted
      EXPECT_EQ(k[static_cast<std::size_t>(i)].x, 10.f * id + i + 0.5f);
      EXPECT_EQ(k[static_cast<std::size_t>(i)].y, 100.f + i + 0.25f);
    }
    const std::optional<cv::Mat> d = db.descriptors(id);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->rows, rows);
    EXPECT_EQ(d->cols, 128);
    EXPECT_EQ(d->type(), CV_8U);
    EXPECT_EQ(d->at<std::uint8_t>(1, 2), static_cast<std::uint8_t>((128 + 2) * 7 + id));
  }
  const std::vector<MatchedPair> pairs = db.matched_pairs();
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].image_id1, 1);
  EXPECT_EQ(pairs[0].image_id2, 2);
  EXPECT_EQ(pairs[0].matches, 3);
  EXPECT_EQ(pairs[2].image_id1, 2);
  EXPECT_EQ(pairs[2].matches, 0);
  EXPECT_EQ(db.matches(1, 2), (FeatureMatches{{0, 2}, {1, 0}, {3, 1}}));
  EXPECT_TRUE(db.matches(2, 3).empty());
  EXPECT_TRUE(db.two_view_geometry_pairs().empty());
  EXPECT_FALSE(db.two_view_geometry(1, 2));
}

TEST_F(ColmapDatabaseTest, SwappedIdsSwapTheColumns) {
  ColmapDatabase db(path(), ColmapDatabase::Access::kReadWrite);
  EXPECT_EQ(db.matches(3, 1), (FeatureMatches{{4, 2}, {0, 3}}));
  EXPECT_EQ(db.matches(1, 3), (FeatureMatches{{2, 4}, {3, 0}}));

  // Written as (3, 1): stored as (1, 3) with the matrices transposed and the pose inverted.
  TwoViewGeometry g;
  g.image_id1 = 3;
  g.image_id2 = 1;
  g.config = TwoViewConfig::kCalibrated;
  g.inliers = {{4, 2}, {0, 3}};
  g.F = Matrix3x3{1, 2, 3, 4, 5, 6, 7, 8, 9};
  g.E = Matrix3x3{0, -3, 2, 3, 0, -1, -2, 1, 0};
  const double half = std::sqrt(0.5);
  g.qvec = {{half, 0, 0, half}};  // 90° about z
  g.tvec = {{1, 2, 3}};
  {
    auto tx = db.begin_write();
    tx.put(g, false);
    tx.commit();
  }
  const std::optional<TwoViewGeometry> stored = db.two_view_geometry(1, 3);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->image_id1, 1);
  EXPECT_EQ(stored->inliers, (FeatureMatches{{2, 4}, {3, 0}}));
  EXPECT_EQ(*stored->F, (Matrix3x3{1, 4, 7, 2, 5, 8, 3, 6, 9}));
  // x3 = R x1 + t with R(90° about z) inverted: x1 = Rᵀ x3 − Rᵀ t, Rᵀ t = (2, −1, 3).
  EXPECT_NEAR((*stored->qvec)[0], half, 1e-15);
  EXPECT_NEAR((*stored->qvec)[3], -half, 1e-15);
  EXPECT_NEAR((*stored->tvec)[0], -2, 1e-12);
  EXPECT_NEAR((*stored->tvec)[1], 1, 1e-12);
  EXPECT_NEAR((*stored->tvec)[2], -3, 1e-12);
  // Read back in the order written, it is what was written.
  const std::optional<TwoViewGeometry> again = db.two_view_geometry(3, 1);
  EXPECT_EQ(again->inliers, g.inliers);
  EXPECT_EQ(*again->F, *g.F);
  EXPECT_EQ(*again->E, *g.E);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR((*again->tvec)[static_cast<std::size_t>(i)], (*g.tvec)[static_cast<std::size_t>(i)],
                1e-12);
  EXPECT_EQ(db.two_view_geometry_pairs(), (std::set<std::int64_t>{colmap_pair_id(1, 3)}));
  // The raw row: COLMAP's layout (H absent, config 2, 2 columns).
  RawDatabase raw(path());
  EXPECT_EQ(raw.count("SELECT config FROM two_view_geometries"), 2);
  EXPECT_EQ(raw.count("SELECT cols FROM two_view_geometries"), 2);
  EXPECT_EQ(raw.count("SELECT length(F) + length(E) + length(qvec) + length(tvec) FROM "
                      "two_view_geometries"),
            72 + 72 + 32 + 24);
  EXPECT_EQ(raw.count("SELECT H IS NULL FROM two_view_geometries"), 1);
}

TEST_F(ColmapDatabaseTest, RowsAreKeptUnlessReplaced) {
  ColmapDatabase db(path(), ColmapDatabase::Access::kReadWrite);
  TwoViewGeometry g{1, 2, TwoViewConfig::kUncalibrated, {{0, 2}}, Matrix3x3{}, {}, {}, {}};
  {
    auto tx = db.begin_write();
    tx.put(g, false);
    tx.commit();
  }
  g.inliers = {{1, 0}, {3, 1}};
  {
    auto tx = db.begin_write();
    expect_error_naming([&] { tx.put(g, false); },
                        {path(), "two_view_geometries", "2147483649", "already has a row"});
  }
  EXPECT_EQ(db.two_view_geometry(1, 2)->inliers, (FeatureMatches{{0, 2}}));
  {
    auto tx = db.begin_write();
    tx.put(g, true);
    tx.commit();
  }
  EXPECT_EQ(db.two_view_geometry(1, 2)->inliers, g.inliers);
  EXPECT_FALSE(db.two_view_geometry(1, 2)->E);
  // An empty row is COLMAP's: rows 0, data NULL, config 0.
  {
    auto tx = db.begin_write();
    tx.put({2, 3, TwoViewConfig::kUndefined, {}, {}, {}, {}, {}}, false);
    tx.commit();
  }
  RawDatabase raw(path());
  EXPECT_EQ(raw.count("SELECT rows + config + (data IS NULL) + (F IS NULL) FROM "
                      "two_view_geometries WHERE pair_id = " +
                      std::to_string(colmap_pair_id(2, 3))),
            2);
}

// A failure after rows were written leaves the file byte for byte as it was.
TEST_F(ColmapDatabaseTest, AnErrorMidwayRollsEverythingBack) {
  const std::string before = file_bytes(path());
  {
    ColmapDatabase db(path(), ColmapDatabase::Access::kReadWrite);
    auto tx = db.begin_write();
    tx.put({1, 2, TwoViewConfig::kUncalibrated, {{0, 2}, {1, 0}}, Matrix3x3{1}, {}, {}, {}}, false);
    tx.put({1, 3, TwoViewConfig::kUncalibrated, {{2, 4}}, Matrix3x3{1}, {}, {}, {}}, false);
    // The third row is refused (an inlier beyond image 3's keypoints): the scope ends uncommitted.
    expect_error_naming(
        [&] {
          tx.put({2, 3, TwoViewConfig::kUncalibrated, {{0, 5}}, {}, {}, {}, {}}, false);
        },
        {"beyond"});
    expect_error_naming([&] { db.begin_write(); }, {"already has a write transaction"});
  }
  EXPECT_TRUE(file_bytes(path()) == before);  // (EXPECT_EQ would print both files)
  const ColmapDatabase db(path(), ColmapDatabase::Access::kReadOnly);
  EXPECT_TRUE(db.two_view_geometry_pairs().empty());
}

TEST_F(ColmapDatabaseTest, ReadOnlyRefusesToWrite) {
  ColmapDatabase db(path(), ColmapDatabase::Access::kReadOnly);
  expect_error_naming([&] { db.begin_write(); }, {path(), "read-only"});
  expect_error_naming(
      [] { ColmapDatabase("/nonexistent/x.db", ColmapDatabase::Access::kReadOnly); },
      {"/nonexistent/x.db", "does not exist"});
}

// Each case damages the fixture's database with |sql| (blobs ?1 …) and expects the error of
// |read| to name the database and every part of |parts|.
struct Damage {
  const char* name;
  std::string sql;
  std::vector<std::vector<std::uint8_t>> blobs;
  std::function<void(const ColmapDatabase&)> read;
  std::vector<std::string> parts;
};

void open_only(const ColmapDatabase&) {}
void list_pairs(const ColmapDatabase& db) { db.matched_pairs(); }

std::vector<Damage> damages() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  return {
      {"keypoint blob too short",
       "UPDATE keypoints SET data = ?1 WHERE image_id = 2",
       {bytes_of(std::vector<float>(5))},
       open_only,
       {"keypoints", "image_id 2", "column data", "20 bytes", "24"}},
      {"keypoint width 3",
       "UPDATE keypoints SET cols = 3 WHERE image_id = 1",
       {},
       open_only,
       {"keypoints", "image_id 1", "cols 3"}},
      {"keypoint not finite",
       "UPDATE keypoints SET data = ?1 WHERE image_id = 2",
       {bytes_of(std::vector<float>{1, 2, 3, nan, 5, 6})},
       [](const ColmapDatabase& db) { db.keypoints(2); },
       {"keypoints", "image_id 2", "column data", "keypoint 1", "finite"}},
      {"keypoints of no image",
       "UPDATE keypoints SET image_id = 9 WHERE image_id = 2",
       {},
       open_only,
       {"keypoints", "image_id 9", "no such image"}},
      {"descriptor width 64",
       "UPDATE descriptors SET cols = 64 WHERE image_id = 3",
       {},
       [](const ColmapDatabase& db) { db.descriptors(3); },
       {"descriptors", "image_id 3", "cols 64"}},
      {"descriptors for other keypoints",
       "UPDATE descriptors SET rows = 2 WHERE image_id = 2",
       {},
       [](const ColmapDatabase& db) { db.descriptors(2); },
       {"descriptors", "image_id 2", "column rows", "2 descriptors for 3 keypoints"}},
      {"match index beyond the keypoints",
       "UPDATE matches SET data = ?1 WHERE pair_id = 2147483649",
       {bytes_of(std::vector<std::uint32_t>{0, 2, 1, 3, 3, 1})},
       [](const ColmapDatabase& db) { db.matches(2, 1); },
       {"matches", "pair_id 2147483649", "column data", "match 1", "keypoint 3 of image 2"}},
      {"match blob of other rows",
       "UPDATE matches SET rows = 4 WHERE pair_id = 2147483649",
       {},
       list_pairs,
       {"matches", "pair_id 2147483649", "column data", "24 bytes", "32"}},
      {"match pair of one image",
       "UPDATE matches SET pair_id = 2147483648 WHERE pair_id = "
       "2147483649",
       {},
       list_pairs,
       {"matches", "pair_id 2147483648", "column pair_id"}},
      {"match of no image",
       "UPDATE matches SET pair_id = 2147483656 WHERE pair_id = 2147483649",
       {},
       list_pairs,
       {"matches", "pair_id 2147483656", "image 9"}},
      {"camera params short",
       "UPDATE cameras SET params = ?1 WHERE camera_id = 2",
       {bytes_of(std::vector<double>{300, 310, 160})},
       open_only,
       {"cameras", "camera_id 2", "column params", "24 bytes", "32"}},
      {"camera model unknown",
       "UPDATE cameras SET model = 5 WHERE camera_id = 2",
       {},
       open_only,
       {"cameras", "camera_id 2", "column model", "camera model 5", "SIMPLE_PINHOLE"}},
      {"camera focal not positive",
       "UPDATE cameras SET params = ?1 WHERE camera_id = 2",
       {bytes_of(std::vector<double>{0, 310, 160, 120})},
       open_only,
       {"cameras", "camera_id 2", "focal length"}},
      {"camera principal point far outside",
       "UPDATE cameras SET params = ?1 WHERE camera_id = 2",
       {bytes_of(std::vector<double>{300, 310, 5000, 120})},
       open_only,
       {"cameras", "camera_id 2", "principal point more than 2 image sizes outside"}},
      {"image of no camera",
       "UPDATE images SET camera_id = 7 WHERE image_id = 3",
       {},
       open_only,
       {"images", "image_id 3", "column camera_id", "camera 7"}},
      {"width as text",
       "UPDATE cameras SET width = 'wide' WHERE camera_id = 1",
       {},
       open_only,
       {"cameras", "camera_id 1", "column width", "not an integer"}},
      {"no qvec column (not 3.8)",
       "DROP TABLE two_view_geometries; CREATE TABLE two_view_geometries (pair_id INTEGER "
       "PRIMARY KEY NOT NULL, rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config "
       "INTEGER NOT NULL, F BLOB, E BLOB, H BLOB)",
       {},
       open_only,
       {"two_view_geometries", "no column qvec", "3.8"}},
      {"no matches table", "DROP TABLE matches", {}, open_only, {"no table matches"}},
  };
}

TEST_F(ColmapDatabaseTest, UntrustedBlobsAreRefusedNamingTableRowAndColumn) {
  const std::string pristine = file_bytes(path());
  for (const Damage& d : damages()) {
    SCOPED_TRACE(d.name);
    {
      std::ofstream(path(), std::ios::binary | std::ios::trunc) << pristine;
      RawDatabase raw(path());
      if (d.blobs.empty())
        raw.exec(d.sql);
      else
        raw.exec_with_blobs(d.sql, d.blobs);
    }
    std::vector<std::string> parts = d.parts;
    parts.push_back(path());
    try {
      const ColmapDatabase db(path(), ColmapDatabase::Access::kReadOnly);
      d.read(db);
      ADD_FAILURE() << "expected oanet::Error";
    } catch (const Error& e) {
      for (const std::string& p : parts)
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
            << "message '" << e.what() << "' lacks '" << p << "'";
    }
  }
}

}  // namespace
}  // namespace oanet::test
