#include "host/colmap/colmap_database.h"

#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "base/error.h"

namespace oanet {
namespace {

constexpr const char* kRebuild =
    "the database is damaged or was not written by COLMAP 3.8: re-create it with colmap "
    "feature_extractor and a matcher";

// Where a value came from: "database 'db.db', table keypoints, image_id 3, column data".
std::string at(const std::string& path, const char* table, const char* key, std::int64_t id,
               const char* column) {
  return detail::concat("database '", path, "', table ", table, ", ", key, " ", id, ", column ",
                        column);
}

// One prepared statement, finalized on every path.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
      throw Error(detail::concat("database '", path, "': cannot prepare \"", sql,
                                 "\": ", sqlite3_errmsg(db), "; ", kRebuild));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind(int index, std::int64_t value) { check(sqlite3_bind_int64(stmt_, index, value)); }
  void bind_null(int index) { check(sqlite3_bind_null(stmt_, index)); }
  void bind_blob(int index, const void* data, std::size_t bytes) {
    check(sqlite3_bind_blob64(stmt_, index, data, bytes, SQLITE_TRANSIENT));
  }
  template <class T, std::size_t n>
  void bind_optional(int index, const std::optional<std::array<T, n>>& value) {
    if (value)
      bind_blob(index, value->data(), sizeof(T) * n);
    else
      bind_null(index);
  }

  // True when a row is ready, false when done; throws on any error (a full disk included).
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(detail::concat("database '", path_, "': ", sqlite3_errmsg(db_), " (",
                               sqlite3_errstr(rc), ")"));
  }

  std::int64_t integer(int column, const std::string& where) const {
    OANET_CHECK(sqlite3_column_type(stmt_, column) == SQLITE_INTEGER, where, ": not an integer; ",
                kRebuild);
    return sqlite3_column_int64(stmt_, column);
  }
  std::string text(int column, const std::string& where) const {
    OANET_CHECK(sqlite3_column_type(stmt_, column) == SQLITE_TEXT, where, ": not text; ", kRebuild);
    return reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
  }
  // A BLOB or NULL column of exactly |bytes| bytes (NULL counts as 0); nullptr when empty.
  const void* blob(int column, std::int64_t bytes, const std::string& where) const {
    const int type = sqlite3_column_type(stmt_, column);
    OANET_CHECK(type == SQLITE_BLOB || type == SQLITE_NULL, where, ": not a blob; ", kRebuild);
    const void* data = sqlite3_column_blob(stmt_, column);
    const std::int64_t stored = sqlite3_column_bytes(stmt_, column);
    OANET_CHECK(stored == bytes, where, ": ", stored, " bytes where ", bytes, " were expected; ",
                kRebuild);
    return bytes == 0 ? nullptr : data;
  }
  bool is_null(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK)
      throw Error(detail::concat("database '", path_, "': ", sqlite3_errmsg(db_)));
  }
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

void execute(sqlite3* db, const char* sql, const std::string& path) {
  Statement s(db, sql, path);
  while (s.step()) {
  }
}

// The rows × cols shape of a blob; |cols_allowed| lists the legal widths.
void check_shape(std::int64_t rows, std::int64_t cols, std::initializer_list<std::int64_t> allowed,
                 const std::string& where) {
  OANET_CHECK(rows >= 0 && rows < (std::int64_t{1} << 31), where, ": rows ", rows,
              " is not a count; ", kRebuild);
  bool ok = false;
  for (const std::int64_t c : allowed) ok = ok || cols == c;
  OANET_CHECK(ok, where, ": cols ", cols, " is not a width COLMAP writes here; ", kRebuild);
}

Matrix3x3 transposed(const Matrix3x3& m) {
  return {m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]};
}

// The inverse pose x1 = Rᵀ x2 − Rᵀ t of x2 = R(q) x1 + t: the conjugate quaternion, −Rᵀ t.
void invert_pose(std::array<double, 4>& q, std::array<double, 3>& t) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double n = w * w + x * x + y * y + z * z;
  const double R[9] = {(w * w + x * x - y * y - z * z) / n,
                       2 * (x * y - w * z) / n,
                       2 * (x * z + w * y) / n,
                       2 * (x * y + w * z) / n,
                       (w * w - x * x + y * y - z * z) / n,
                       2 * (y * z - w * x) / n,
                       2 * (x * z - w * y) / n,
                       2 * (y * z + w * x) / n,
                       (w * w - x * x - y * y + z * z) / n};
  const std::array<double, 3> old = t;
  for (int i = 0; i < 3; ++i)
    t[static_cast<std::size_t>(i)] = -(R[i] * old[0] + R[3 + i] * old[1] + R[6 + i] * old[2]);
  q = {w, -x, -y, -z};
}

// The pair's geometry with image 1 and 2 exchanged.
TwoViewGeometry swapped(TwoViewGeometry g) {
  std::swap(g.image_id1, g.image_id2);
  for (auto& m : g.inliers) std::swap(m[0], m[1]);
  if (g.F) g.F = transposed(*g.F);
  if (g.E) g.E = transposed(*g.E);
  if (g.qvec && g.tvec) invert_pose(*g.qvec, *g.tvec);
  return g;
}

template <std::size_t n>
std::optional<std::array<double, n>> read_doubles(const Statement& s, int column,
                                                  const std::string& where) {
  if (s.is_null(column)) return std::nullopt;
  std::array<double, n> v{};
  std::memcpy(v.data(), s.blob(column, sizeof(double) * n, where), sizeof(double) * n);
  for (const double x : v) OANET_CHECK(std::isfinite(x), where, ": holds ", x, "; ", kRebuild);
  return v;
}

}  // namespace

std::int64_t colmap_pair_id(std::int64_t image_id1, std::int64_t image_id2) {
  OANET_CHECK(image_id1 >= 0 && image_id1 < kColmapMaxImageId && image_id2 >= 0 &&
                  image_id2 < kColmapMaxImageId && image_id1 != image_id2,
              "image ids ", image_id1, " and ", image_id2,
              " make no COLMAP pair (two different "
              "ids in [0, 2147483647) are needed)");
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return kColmapMaxImageId * image_id1 + image_id2;
}

std::array<std::int64_t, 2> colmap_image_ids(std::int64_t pair_id, const std::string& where) {
  const std::int64_t id2 = pair_id % kColmapMaxImageId;
  const std::int64_t id1 = pair_id / kColmapMaxImageId;
  OANET_CHECK(pair_id >= 0 && id1 < id2, where, ": pair_id ", pair_id,
              " encodes no pair of image ids id1 < id2 (2147483647·id1 + id2); ", kRebuild);
  return {id1, id2};
}

ColmapDatabase::ColmapDatabase(const std::string& path, Access access)
    : path_(path), access_(access) {
  OANET_CHECK(!std::filesystem::exists(path) || std::filesystem::is_regular_file(path),
              "COLMAP database '", path,
              "' is not a file (a folder, FIFO or device): give the file colmap "
              "feature_extractor wrote (--database_path)");
  OANET_CHECK(std::filesystem::is_regular_file(path), "COLMAP database '", path,
              "' does not exist: give the file colmap feature_extractor wrote (--database_path)");
  const int flags = access == Access::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    throw Error(detail::concat("COLMAP database '", path, "' cannot be opened: ", why));
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, 5000);  // a COLMAP still writing it: wait, then fail with "locked"
  try {
    check_schema();
    read_cameras();
    read_images();
    read_keypoint_rows();
  } catch (...) {
    sqlite3_close_v2(db_);
    throw;
  }
}

ColmapDatabase::~ColmapDatabase() { sqlite3_close_v2(db_); }

void ColmapDatabase::check_schema() const {
  const std::map<std::string, std::vector<std::string>> kTables = {
      {"cameras", {"camera_id", "model", "width", "height", "params", "prior_focal_length"}},
      {"images", {"image_id", "name", "camera_id"}},
      {"keypoints", {"image_id", "rows", "cols", "data"}},
      {"descriptors", {"image_id", "rows", "cols", "data"}},
      {"matches", {"pair_id", "rows", "cols", "data"}},
      {"two_view_geometries",
       {"pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec", "tvec"}},
  };
  for (const auto& [table, columns] : kTables) {
    Statement s(db_, "PRAGMA table_info(" + table + ")", path_);
    std::set<std::string> found;
    while (s.step()) found.insert(s.text(1, "database '" + path_ + "', table " + table));
    OANET_CHECK(!found.empty(), "database '", path_, "' has no table ", table,
                ": not a COLMAP feature database (COLMAP 3.8 creates it with colmap "
                "feature_extractor)");
    for (const std::string& c : columns)
      OANET_CHECK(found.count(c), "database '", path_, "', table ", table, " has no column ", c,
                  ": not the COLMAP 3.8 schema; re-create the database with COLMAP 3.8");
  }
}

void ColmapDatabase::read_cameras() {
  Statement s(db_,
              "SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras",
              path_);
  while (s.step()) {
    DatabaseCamera c;
    c.camera_id = s.integer(0, "database '" + path_ + "', table cameras, column camera_id");
    const auto where = [&](const char* column) {
      return at(path_, "cameras", "camera_id", c.camera_id, column);
    };
    const std::int64_t model = s.integer(1, where("model"));
    const std::optional<CameraModel> known = camera_model_from_id(model);
    OANET_CHECK(known, where("model"), ": camera model ", model, " is not supported (",
                supported_camera_models(),
                "); re-run colmap feature_extractor with "
                "--ImageReader.camera_model set to one of them");
    c.camera.model = *known;
    c.camera.width = s.integer(2, where("width"));
    c.camera.height = s.integer(3, where("height"));
    const int count = camera_param_count(c.camera.model);
    c.camera.params.resize(static_cast<std::size_t>(count));
    std::memcpy(c.camera.params.data(),
                s.blob(4, static_cast<std::int64_t>(sizeof(double)) * count, where("params")),
                sizeof(double) * static_cast<std::size_t>(count));
    c.prior_focal_length = s.integer(5, where("prior_focal_length")) != 0;
    const std::string why = why_not_a_camera(c.camera);
    OANET_CHECK(why.empty(), where("params"), ": the camera ", why);
    cameras_[c.camera_id] = std::move(c);
  }
}

void ColmapDatabase::read_images() {
  Statement s(db_, "SELECT image_id, name, camera_id FROM images ORDER BY image_id", path_);
  while (s.step()) {
    DatabaseImage image;
    image.image_id = s.integer(0, "database '" + path_ + "', table images, column image_id");
    const auto where = [&](const char* column) {
      return at(path_, "images", "image_id", image.image_id, column);
    };
    OANET_CHECK(image.image_id >= 0 && image.image_id < kColmapMaxImageId, where("image_id"),
                ": out of COLMAP's range [0, 2147483647); ", kRebuild);
    image.name = s.text(1, where("name"));
    image.camera_id = s.integer(2, where("camera_id"));
    OANET_CHECK(cameras_.count(image.camera_id), where("camera_id"), ": camera ", image.camera_id,
                " is not in the cameras table; ", kRebuild);
    image_index_[image.image_id] = images_.size();
    images_.push_back(std::move(image));
  }
}

void ColmapDatabase::read_keypoint_rows() {
  Statement s(db_, "SELECT image_id, rows, cols, length(data) FROM keypoints", path_);
  while (s.step()) {
    const std::int64_t id =
        s.integer(0, "database '" + path_ + "', table keypoints, column image_id");
    const auto where = [&](const char* column) {
      return at(path_, "keypoints", "image_id", id, column);
    };
    OANET_CHECK(image_index_.count(id), where("image_id"), ": no such image; ", kRebuild);
    KeypointRow row{s.integer(1, where("rows")), s.integer(2, where("cols"))};
    check_shape(row.rows, row.cols, {2, 4, 6}, where("rows/cols"));
    const std::int64_t bytes = s.is_null(3) ? 0 : s.integer(3, where("data"));
    OANET_CHECK(bytes == row.rows * row.cols * 4, where("data"), ": ", bytes, " bytes where ",
                row.rows, " rows × ", row.cols, " float32 = ", row.rows * row.cols * 4,
                " were expected; ", kRebuild);
    keypoint_rows_[id] = row;
  }
}

const DatabaseImage& ColmapDatabase::image(std::int64_t image_id) const {
  const auto it = image_index_.find(image_id);
  OANET_CHECK(it != image_index_.end(), "database '", path_, "' has no image with image_id ",
              image_id, "; ", kRebuild);
  return images_[it->second];
}

const DatabaseCamera& ColmapDatabase::camera_of(std::int64_t image_id) const {
  return cameras_.at(image(image_id).camera_id);
}

std::int64_t ColmapDatabase::keypoint_count(std::int64_t image_id) const {
  image(image_id);
  const auto it = keypoint_rows_.find(image_id);
  return it == keypoint_rows_.end() ? 0 : it->second.rows;
}

std::vector<cv::Point2f> ColmapDatabase::keypoints(std::int64_t image_id) const {
  const std::int64_t rows = keypoint_count(image_id);
  std::vector<cv::Point2f> points;
  if (rows == 0) return points;
  const auto where = [&](const char* column) {
    return at(path_, "keypoints", "image_id", image_id, column);
  };
  Statement s(db_, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?", path_);
  s.bind(1, image_id);
  OANET_CHECK(s.step(), where("data"), ": the row went missing while reading");
  const std::int64_t n = s.integer(0, where("rows")), cols = s.integer(1, where("cols"));
  check_shape(n, cols, {2, 4, 6}, where("rows/cols"));
  OANET_CHECK(n == rows, where("rows"), ": changed from ", rows, " to ", n,
              " while the database was open (is COLMAP writing it?)");
  const auto* data = static_cast<const float*>(s.blob(2, n * cols * 4, where("data")));
  points.resize(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    float xy[2];
    std::memcpy(xy, data + i * cols, sizeof(xy));  // blobs need not be aligned
    OANET_CHECK(std::isfinite(xy[0]) && std::isfinite(xy[1]), where("data"), ": keypoint ", i,
                " is at (", xy[0], ", ", xy[1], "), not a finite position; ", kRebuild);
    points[static_cast<std::size_t>(i)] = {xy[0], xy[1]};
  }
  return points;
}

bool ColmapDatabase::has_descriptors(std::int64_t image_id) const {
  image(image_id);
  Statement s(db_, "SELECT 1 FROM descriptors WHERE image_id = ?", path_);
  s.bind(1, image_id);
  return s.step();
}

std::optional<cv::Mat> ColmapDatabase::descriptors(std::int64_t image_id) const {
  const std::int64_t keypoints = keypoint_count(image_id);
  const auto where = [&](const char* column) {
    return at(path_, "descriptors", "image_id", image_id, column);
  };
  Statement s(db_, "SELECT rows, cols, data FROM descriptors WHERE image_id = ?", path_);
  s.bind(1, image_id);
  if (!s.step()) return std::nullopt;
  const std::int64_t rows = s.integer(0, where("rows")), cols = s.integer(1, where("cols"));
  check_shape(rows, cols, {128}, where("rows/cols"));
  OANET_CHECK(rows == keypoints, where("rows"), ": ", rows, " descriptors for ", keypoints,
              " keypoints; ", kRebuild);
  cv::Mat d(static_cast<int>(rows), 128, CV_8U);
  if (rows > 0) std::memcpy(d.data, s.blob(2, rows * 128, where("data")), d.total());
  return d;
}

std::vector<MatchedPair> ColmapDatabase::matched_pairs() const {
  Statement s(db_, "SELECT pair_id, rows, cols, length(data) FROM matches ORDER BY pair_id", path_);
  std::vector<MatchedPair> pairs;
  while (s.step()) {
    const std::int64_t pair_id =
        s.integer(0, "database '" + path_ + "', table matches, column pair_id");
    const auto where = [&](const char* column) {
      return at(path_, "matches", "pair_id", pair_id, column);
    };
    const auto ids = colmap_image_ids(pair_id, where("pair_id"));
    for (const std::int64_t id : ids)
      OANET_CHECK(image_index_.count(id), where("pair_id"), ": image ", id,
                  " is not in the images table; ", kRebuild);
    MatchedPair p{ids[0], ids[1], s.integer(1, where("rows"))};
    check_shape(p.matches, s.integer(2, where("cols")), {2}, where("rows/cols"));
    const std::int64_t bytes = s.is_null(3) ? 0 : s.integer(3, where("data"));
    OANET_CHECK(bytes == p.matches * 8, where("data"), ": ", bytes, " bytes where ", p.matches,
                " rows × 2 uint32 = ", p.matches * 8, " were expected; ", kRebuild);
    pairs.push_back(p);
  }
  return pairs;
}

FeatureMatches ColmapDatabase::matches(std::int64_t image_id1, std::int64_t image_id2) const {
  const std::int64_t pair_id = colmap_pair_id(image_id1, image_id2);
  const bool swap = image_id1 > image_id2;
  const std::int64_t first = swap ? image_id2 : image_id1, second = swap ? image_id1 : image_id2;
  const std::array<std::int64_t, 2> counts = {keypoint_count(first), keypoint_count(second)};
  const auto where = [&](const char* column) {
    return at(path_, "matches", "pair_id", pair_id, column);
  };
  Statement s(db_, "SELECT rows, cols, data FROM matches WHERE pair_id = ?", path_);
  s.bind(1, pair_id);
  FeatureMatches m;
  if (!s.step()) return m;
  const std::int64_t rows = s.integer(0, where("rows"));
  check_shape(rows, s.integer(1, where("cols")), {2}, where("rows/cols"));
  const auto* data = static_cast<const std::uint8_t*>(s.blob(2, rows * 8, where("data")));
  m.resize(static_cast<std::size_t>(rows));
  for (std::int64_t r = 0; r < rows; ++r) {
    std::array<std::uint32_t, 2>& match = m[static_cast<std::size_t>(r)];
    std::memcpy(match.data(), data + r * 8, 8);
    for (int c = 0; c < 2; ++c)
      OANET_CHECK(match[static_cast<std::size_t>(c)] < counts[static_cast<std::size_t>(c)],
                  where("data"), ": match ", r, " refers to keypoint ",
                  match[static_cast<std::size_t>(c)], " of image ", c ? second : first,
                  ", which has ", counts[static_cast<std::size_t>(c)], "; ", kRebuild);
    if (swap) std::swap(match[0], match[1]);
  }
  return m;
}

std::set<std::int64_t> ColmapDatabase::two_view_geometry_pairs() const {
  Statement s(db_, "SELECT pair_id FROM two_view_geometries", path_);
  std::set<std::int64_t> ids;
  while (s.step())
    ids.insert(s.integer(0, "database '" + path_ + "', table two_view_geometries, column pair_id"));
  return ids;
}

std::optional<TwoViewGeometry> ColmapDatabase::two_view_geometry(std::int64_t image_id1,
                                                                 std::int64_t image_id2) const {
  const std::int64_t pair_id = colmap_pair_id(image_id1, image_id2);
  const auto where = [&](const char* column) {
    return at(path_, "two_view_geometries", "pair_id", pair_id, column);
  };
  Statement s(db_,
              "SELECT rows, cols, data, config, F, E, qvec, tvec FROM two_view_geometries "
              "WHERE pair_id = ?",
              path_);
  s.bind(1, pair_id);
  if (!s.step()) return std::nullopt;
  TwoViewGeometry g;
  g.image_id1 = std::min(image_id1, image_id2);
  g.image_id2 = std::max(image_id1, image_id2);
  const std::int64_t rows = s.integer(0, where("rows"));
  check_shape(rows, s.integer(1, where("cols")), {2}, where("rows/cols"));
  const auto* data = static_cast<const std::uint8_t*>(s.blob(2, rows * 8, where("data")));
  g.inliers.resize(static_cast<std::size_t>(rows));
  for (std::int64_t r = 0; r < rows; ++r)
    std::memcpy(g.inliers[static_cast<std::size_t>(r)].data(), data + r * 8, 8);
  g.config = static_cast<TwoViewConfig>(s.integer(3, where("config")));
  g.F = read_doubles<9>(s, 4, where("F"));
  g.E = read_doubles<9>(s, 5, where("E"));
  g.qvec = read_doubles<4>(s, 6, where("qvec"));
  g.tvec = read_doubles<3>(s, 7, where("tvec"));
  return image_id1 > image_id2 ? swapped(std::move(g)) : g;
}

ColmapDatabase::Transaction ColmapDatabase::begin_write() {
  OANET_CHECK(access_ == Access::kReadWrite, "database '", path_,
              "' was opened read-only and cannot be written");
  OANET_CHECK(!in_transaction_, "database '", path_, "' already has a write transaction open");
  return Transaction(*this);
}

ColmapDatabase::Transaction::Transaction(ColmapDatabase& db) : db_(db) {
  // IMMEDIATE: the write lock now, so that nothing else writes between our reads and the commit.
  execute(db_.db_, "BEGIN IMMEDIATE", db_.path_);
  db_.in_transaction_ = true;
}

ColmapDatabase::Transaction::~Transaction() {
  if (open_ && !sqlite3_get_autocommit(db_.db_))
    sqlite3_exec(db_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
  db_.in_transaction_ = false;
}

void ColmapDatabase::Transaction::put(const TwoViewGeometry& geometry, bool replace) {
  OANET_CHECK(open_, "database '", db_.path_, "': the transaction is already committed");
  const std::int64_t pair_id = colmap_pair_id(geometry.image_id1, geometry.image_id2);
  const TwoViewGeometry g = geometry.image_id1 > geometry.image_id2 ? swapped(geometry) : geometry;
  const std::array<std::int64_t, 2> counts = {db_.keypoint_count(g.image_id1),
                                              db_.keypoint_count(g.image_id2)};
  for (const auto& m : g.inliers)
    OANET_CHECK(m[0] < counts[0] && m[1] < counts[1], "pair of images ", g.image_id1, " and ",
                g.image_id2, ": inlier (", m[0], ", ", m[1], ") is beyond their ", counts[0],
                " and ", counts[1], " keypoints");
  for (const auto* m : {&g.F, &g.E})
    if (*m)
      for (const double v : **m)
        OANET_CHECK(std::isfinite(v), "pair of images ", g.image_id1, " and ", g.image_id2,
                    ": a matrix to write holds ", v);
  if (!replace) {
    Statement existing(db_.db_, "SELECT 1 FROM two_view_geometries WHERE pair_id = ?", db_.path_);
    existing.bind(1, pair_id);
    OANET_CHECK(!existing.step(),
                at(db_.path_, "two_view_geometries", "pair_id", pair_id, "pair_id"),
                ": the pair already has a row, and it is kept unless replaced");
  }
  Statement s(db_.db_,
              std::string(replace ? "INSERT OR REPLACE" : "INSERT") +
                  " INTO two_view_geometries (pair_id, rows, cols, data, config, F, E, H, qvec, "
                  "tvec) VALUES (?, ?, 2, ?, ?, ?, ?, NULL, ?, ?)",
              db_.path_);
  s.bind(1, pair_id);
  s.bind(2, static_cast<std::int64_t>(g.inliers.size()));
  if (g.inliers.empty())
    s.bind_null(3);
  else
    s.bind_blob(3, g.inliers.data(), g.inliers.size() * 8);
  s.bind(4, static_cast<int>(g.config));
  s.bind_optional(5, g.F);
  s.bind_optional(6, g.E);
  s.bind_optional(7, g.qvec);
  s.bind_optional(8, g.tvec);
  s.step();
}

void ColmapDatabase::Transaction::commit() {
  OANET_CHECK(open_, "database '", db_.path_, "': the transaction is already committed");
  execute(db_.db_, "COMMIT", db_.path_);
  open_ = false;
}

}  // namespace oanet
