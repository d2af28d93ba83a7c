// COLMAP 3.8's feature database (SQLite, Debian's libsqlite3): cameras, images, keypoints,
// descriptors and matches read, `two_view_geometries` written. The schema is the one COLMAP 3.8's
// feature_extractor creates (its CREATE TABLE statements: tests/colmap/colmap_test_database.h).
// Every blob is untrusted: its size must be rows·cols·sizeof(element), match indices must lie
// within their image's keypoints, coordinates and parameters must be finite; an error names the
// database, the table, the row id and the column.
//
// Pairs: pair_id = 2147483647·id1 + id2 with id1 < id2, and a pair's blobs hold image id1's
// column first. Asked for (id2, id1), the reader swaps the columns, and the writer swaps them back.
// Keypoints are returned as stored, in COLMAP's pixels (camera_model.h converts).
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "host/colmap/camera_model.h"
#include "host/core/pair_frames.h"

struct sqlite3;

namespace oanet {

// COLMAP's kMaxNumImages: image ids lie in [0, 2147483647) and make the pair ids.
inline constexpr std::int64_t kColmapMaxImageId = 2147483647;

// The pair id of two image ids in either order; throws oanet::Error unless both are in
// [0, kColmapMaxImageId) and differ.
std::int64_t colmap_pair_id(std::int64_t image_id1, std::int64_t image_id2);
// The image ids (id1 < id2) of |pair_id|; throws oanet::Error naming |where| when it encodes none.
std::array<std::int64_t, 2> colmap_image_ids(std::int64_t pair_id, const std::string& where);

// COLMAP's TwoViewGeometry::ConfigurationType values this project writes or reads back.
enum class TwoViewConfig : int {
  kUndefined = 0,  // not verified (too few matches or inliers): no inliers, no matrices
  kDegenerate = 1,
  kCalibrated = 2,    // both cameras have a focal length prior: E (and F) with the pose
  kUncalibrated = 3,  // F only
};

struct DatabaseCamera {
  std::int64_t camera_id = 0;
  Camera camera;
  bool prior_focal_length = false;  // COLMAP's "the focal length is known" (EXIF or given)
};

struct DatabaseImage {
  std::int64_t image_id = 0;
  std::string name;  // relative to the image folder
  std::int64_t camera_id = 0;
};

struct MatchedPair {
  std::int64_t image_id1 = 0, image_id2 = 0;  // id1 < id2
  std::int64_t matches = 0;                   // the row's `rows`
};

using FeatureMatches = std::vector<std::array<std::uint32_t, 2>>;  // (index in 1, index in 2)

struct TwoViewGeometry {
  std::int64_t image_id1 = 0, image_id2 = 0;  // any order: inliers and matrices are in it
  TwoViewConfig config = TwoViewConfig::kUndefined;
  FeatureMatches inliers;
  // Row-major; F in COLMAP's pixels (x2ᵀ F x1 = 0), E in normalized coordinates; the relative
  // pose x2 = R(qvec)·x1 + tvec with qvec = (w, x, y, z). Absent ones are stored as NULL.
  std::optional<Matrix3x3> F, E;
  std::optional<std::array<double, 4>> qvec;
  std::optional<std::array<double, 3>> tvec;
};

class ColmapDatabase {
 public:
  enum class Access { kReadOnly, kReadWrite };

  // Opens an existing database, checks that the 3.8 tables and columns are there and reads the
  // cameras, images and keypoint counts (every row checked).
  ColmapDatabase(const std::string& path, Access access);
  ~ColmapDatabase();
  ColmapDatabase(const ColmapDatabase&) = delete;
  ColmapDatabase& operator=(const ColmapDatabase&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<DatabaseImage>& images() const { return images_; }
  // Throws oanet::Error naming the database when there is no such image.
  const DatabaseImage& image(std::int64_t image_id) const;
  const DatabaseCamera& camera_of(std::int64_t image_id) const;

  // The image's keypoint positions (x, y) in COLMAP's pixels; empty without a keypoints row.
  std::vector<cv::Point2f> keypoints(std::int64_t image_id) const;
  // How many keypoints the image has (0 without a row), without reading the blob.
  std::int64_t keypoint_count(std::int64_t image_id) const;
  // rows×128 CV_8U, one row per keypoint; nullopt without a descriptors row.
  std::optional<cv::Mat> descriptors(std::int64_t image_id) const;
  bool has_descriptors(std::int64_t image_id) const;

  // Every row of `matches`, in pair_id order.
  std::vector<MatchedPair> matched_pairs() const;
  // The matches of a pair, columns in the order asked; empty without a row.
  FeatureMatches matches(std::int64_t image_id1, std::int64_t image_id2) const;

  // The pair ids that have a `two_view_geometries` row.
  std::set<std::int64_t> two_view_geometry_pairs() const;
  // The row of a pair, inliers and matrices in the order asked (F transposed, E transposed and
  // the pose inverted when swapped); nullopt without one.
  std::optional<TwoViewGeometry> two_view_geometry(std::int64_t image_id1,
                                                   std::int64_t image_id2) const;

  // One write transaction (BEGIN IMMEDIATE … COMMIT): nothing is visible to other connections
  // until commit(), and destroyed uncommitted (any error on the way) it rolls back, so the file
  // is left as it was. One at a time per database.
  class Transaction {
   public:
    ~Transaction();
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;
    // Writes the pair's row; an existing row is an error unless |replace|.
    void put(const TwoViewGeometry& geometry, bool replace);
    void commit();

   private:
    friend class ColmapDatabase;
    explicit Transaction(ColmapDatabase& db);
    ColmapDatabase& db_;
    bool open_ = true;
  };
  Transaction begin_write();

 private:
  struct KeypointRow {
    std::int64_t rows = 0, cols = 0;
  };
  void check_schema() const;
  void read_cameras();
  void read_images();
  void read_keypoint_rows();

  std::string path_;
  Access access_;
  sqlite3* db_ = nullptr;
  std::vector<DatabaseImage> images_;
  std::map<std::int64_t, std::size_t> image_index_;  // image_id → images_
  std::map<std::int64_t, DatabaseCamera> cameras_;
  std::map<std::int64_t, KeypointRow> keypoint_rows_;
  bool in_transaction_ = false;
};

}  // namespace oanet
