// A COLMAP 3.8 feature database written row by row in a test, blobs as raw bytes, so that a test
// can store exactly what COLMAP stores, or anything else. The schema is COLMAP 3.8's, as
// `sqlite3 database.db .schema` prints it for a database its feature_extractor created.
#pragma once
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "tests/support/file_bytes.h"

namespace oanet::test {

inline constexpr const char* kColmap38Schema = R"(
CREATE TABLE cameras   (camera_id            INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,    model                INTEGER                             NOT NULL,    width                INTEGER                             NOT NULL,    height               INTEGER                             NOT NULL,    params               BLOB,    prior_focal_length   INTEGER                             NOT NULL);
CREATE TABLE images   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,    name       TEXT                                NOT NULL UNIQUE,    camera_id  INTEGER                             NOT NULL,    prior_qw   REAL,    prior_qx   REAL,    prior_qy   REAL,    prior_qz   REAL,    prior_tx   REAL,    prior_ty   REAL,    prior_tz   REAL,CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));
CREATE UNIQUE INDEX index_name ON images(name);
CREATE TABLE keypoints   (image_id  INTEGER  PRIMARY KEY  NOT NULL,    rows      INTEGER               NOT NULL,    cols      INTEGER               NOT NULL,    data      BLOB,FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE descriptors   (image_id  INTEGER  PRIMARY KEY  NOT NULL,    rows      INTEGER               NOT NULL,    cols      INTEGER               NOT NULL,    data      BLOB,FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE matches   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,    rows     INTEGER               NOT NULL,    cols     INTEGER               NOT NULL,    data     BLOB);
CREATE TABLE two_view_geometries   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,    rows     INTEGER               NOT NULL,    cols     INTEGER               NOT NULL,    data     BLOB,    config   INTEGER               NOT NULL,    F        BLOB,    E        BLOB,    H        BLOB,    qvec     BLOB,    tvec     BLOB);
)";

template <class T>
std::vector<std::uint8_t> bytes_of(const std::vector<T>& values) {
  std::vector<std::uint8_t> b(values.size() * sizeof(T));
  if (!b.empty()) std::memcpy(b.data(), values.data(), b.size());
  return b;
}

// A writable connection to a new or existing database file (raw SQL for the tests).
class RawDatabase {
 public:
  explicit RawDatabase(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK) << path;
  }
  ~RawDatabase() { sqlite3_close(db_); }
  RawDatabase(const RawDatabase&) = delete;
  RawDatabase& operator=(const RawDatabase&) = delete;

  void exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << sql << ": " << (error ? error : "");
    sqlite3_free(error);
  }
  // |sql| with ?1 … bound to |blobs| in order (an empty blob binds NULL).
  void exec_with_blobs(const std::string& sql,
                       const std::vector<std::vector<std::uint8_t>>& blobs) {
    sqlite3_stmt* s = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      const int index = static_cast<int>(i) + 1;
      if (blobs[i].empty())
        sqlite3_bind_null(s, index);
      else
        sqlite3_bind_blob(s, index, blobs[i].data(), static_cast<int>(blobs[i].size()),
                          SQLITE_TRANSIENT);
    }
    EXPECT_EQ(sqlite3_step(s), SQLITE_DONE) << sql << ": " << sqlite3_errmsg(db_);
    sqlite3_finalize(s);
  }
  std::int64_t count(const std::string& sql) {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    std::int64_t n = -1;
    if (sqlite3_step(s) == SQLITE_ROW) n = sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    return n;
  }

  void add_camera(std::int64_t id, int model, int width, int height,
                  const std::vector<double>& params, bool prior_focal) {
    exec_with_blobs("INSERT INTO cameras VALUES (" + std::to_string(id) + ", " +
                        std::to_string(model) + ", " + std::to_string(width) + ", " +
                        std::to_string(height) + ", ?1, " + (prior_focal ? "1" : "0") + ")",
                    {bytes_of(params)});
  }
  void add_image(std::int64_t id, const std::string& name, std::int64_t camera) {
    exec("INSERT INTO images (image_id, name, camera_id) VALUES (" + std::to_string(id) + ", '" +
         name + "', " + std::to_string(camera) + ")");
  }
  void add_blob_row(const std::string& table, std::int64_t id, std::int64_t rows, std::int64_t cols,
                    const std::vector<std::uint8_t>& data) {
    exec_with_blobs("INSERT INTO " + table + " VALUES (" + std::to_string(id) + ", " +
                        std::to_string(rows) + ", " + std::to_string(cols) + ", ?1)",
                    {data});
  }

 private:
  sqlite3* db_ = nullptr;
};

// Every row of every table as text (blobs in hex), tables by name, rows by their first column:
// equal for two databases with the same rows, whatever their pages, journal or WAL.
inline std::string database_rows(const std::string& path) {
  sqlite3* db = nullptr;
  std::string out;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open " + path;
  }
  std::vector<std::string> tables;
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name", -1,
                     &s, nullptr);
  while (sqlite3_step(s) == SQLITE_ROW)
    tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(s, 0)));
  sqlite3_finalize(s);
  for (const std::string& table : tables) {
    out += "table " + table + "\n";
    sqlite3_prepare_v2(db, ("SELECT * FROM " + table + " ORDER BY 1").c_str(), -1, &s, nullptr);
    while (sqlite3_step(s) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(s); ++c) {
        const auto* bytes = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, c));
        const int n = sqlite3_column_bytes(s, c);
        out += std::to_string(sqlite3_column_type(s, c)) + ":";
        for (int i = 0; i < n; ++i) {
          static const char* kHex = "0123456789abcdef";
          out += kHex[bytes[i] >> 4];
          out += kHex[bytes[i] & 15];
        }
        out += " ";
      }
      out += "\n";
    }
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
  return out;
}

}  // namespace oanet::test
