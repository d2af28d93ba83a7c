// Reading COLMAP sparse models: text and binary files made here (and, where `colmap` is on PATH,
// converted by COLMAP itself), read back exactly; the folder's format detected; every kind of bad
// record an error naming the file, the record and the field.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "host/colmap/reconstruction.h"
#include "tests/colmap/synthetic_model.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::TempPath;

const Camera kCamera{CameraModel::kOpenCV, 640, 480, {500, 505, 321, 241, -0.1, 0.02, 1e-3, -2e-3}};

Reconstruction small_model() { return test::synthetic_reconstruction(kCamera, 4, 10, 60); }

void expect_same(const Reconstruction& a, const Reconstruction& b, double tolerance) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, c] : a.cameras) {
    const Camera& d = b.cameras.at(id);
    EXPECT_EQ(c.model, d.model);
    EXPECT_EQ(c.width, d.width);
    EXPECT_EQ(c.height, d.height);
    EXPECT_EQ(c.params, d.params);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, im] : a.images) {
    const ColmapImage& jm = b.images.at(id);
    EXPECT_EQ(im.name, jm.name);
    EXPECT_EQ(im.camera_id, jm.camera_id);
    EXPECT_LT((im.R - jm.R).cwiseAbs().maxCoeff(), tolerance) << im.name;
    EXPECT_LT((im.t - jm.t).cwiseAbs().maxCoeff(), tolerance) << im.name;
    ASSERT_EQ(im.points2D.size(), jm.points2D.size());
    for (std::size_t k = 0; k < im.points2D.size(); ++k)
      EXPECT_LT((im.points2D[k] - jm.points2D[k]).norm(), tolerance);
    EXPECT_EQ(im.point3D_ids, jm.point3D_ids);
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (const auto& [id, p] : a.points) {
    const Point3D& q = b.points.at(id);
    EXPECT_LT((p.xyz - q.xyz).norm(), tolerance);
    ASSERT_EQ(p.track.size(), q.track.size());
    for (std::size_t k = 0; k < p.track.size(); ++k) {
      EXPECT_EQ(p.track[k].image_id, q.track[k].image_id);
      EXPECT_EQ(p.track[k].point2D_index, q.track[k].point2D_index);
    }
  }
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// |path| with its |line|-th line (1-based) replaced.
void replace_line(const std::string& path, int line, const std::string& text) {
  std::istringstream in(read(path));
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) out += (n == line ? text : l) + "\n";
  write(path, out);
}

int line_of(const std::string& path, const std::string& start) {
  std::istringstream in(read(path));
  std::string l;
  for (int n = 1; std::getline(in, l); ++n)
    if (l.rfind(start, 0) == 0) return n;
  return -1;
}

bool colmap_available() { return std::system("command -v colmap >/dev/null 2>&1") == 0; }

TEST(ColmapModel, TextAndBinaryReadBackWhatWasWritten) {
  const Reconstruction m = small_model();
  ASSERT_GE(m.points.size(), 30u);
  TempPath text("_txt"), binary("_bin");
  test::write_text_model(m, text.str());
  test::write_binary_model(m, binary.str());
  const Reconstruction t = read_reconstruction(text.str());
  const Reconstruction b = read_reconstruction(binary.str());
  EXPECT_NE(t.source.find("(text)"), std::string::npos);
  EXPECT_NE(b.source.find("(binary)"), std::string::npos);
  expect_same(m, t, 1e-12);
  expect_same(m, b, 1e-12);
}

TEST(ColmapModel, AHandWrittenModelReadsAsWritten) {
  // COLMAP's pixels (upper-left centre at 0.5) become the project's: 0.5 less.
  TempPath dir("_hand");
  std::filesystem::create_directories(dir.str());
  write(dir.str() + "/cameras.txt", "# cameras\n7 SIMPLE_RADIAL 800 600 700 400 300 -0.05\n");
  write(dir.str() + "/images.txt",
        "# images\n3 1 0 0 0 0.5 0 0 7 a.jpg\n10.5 20.5 5 1 1 -1\n"
        "4 0.9238795325112867 0 0.3826834323650898 0 -1 0 0 7 b.jpg\n\n");
  write(dir.str() + "/points3D.txt", "5 0 0 4 255 255 255 0.25 3 0\n");
  const Reconstruction m = read_reconstruction(dir.str());
  const ColmapImage& a = m.images.at(3);
  EXPECT_EQ(a.points2D[0], Eigen::Vector2d(10, 20));
  EXPECT_EQ(a.points2D[1], Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(a.point3D_ids, (std::vector<std::int64_t>{5, kNoPoint3D}));
  EXPECT_EQ(a.t, Eigen::Vector3d(0.5, 0, 0));
  const ColmapImage& b = m.images.at(4);
  EXPECT_TRUE(b.points2D.empty());                // its POINTS2D line is empty
  EXPECT_NEAR(b.R(0, 2), std::sqrt(0.5), 1e-15);  // 45° about y
  EXPECT_EQ(intrinsics_matrix(camera_of(m, a)),
            (std::array<double, 9>{700, 0, 399.5, 0, 700, 299.5, 0, 0, 1}));
  ASSERT_EQ(m.points.at(5).track.size(), 1u);
  EXPECT_EQ(m.points.at(5).error, 0.25);
}

TEST(ColmapModel, BothFormatsAgreeWithColmapsOwnConverter) {
  if (!colmap_available()) GTEST_SKIP() << "colmap is not on PATH";
  const Reconstruction m = small_model();
  TempPath text("_txt"), binary("_bin"), to_bin("_to_bin"), to_txt("_to_txt");
  test::write_text_model(m, text.str());
  test::write_binary_model(m, binary.str());
  std::filesystem::create_directories(to_bin.str());
  std::filesystem::create_directories(to_txt.str());
  const std::string convert = "colmap model_converter --input_path ";
  ASSERT_EQ(std::system((convert + text.str() + " --output_path " + to_bin.str() +
                         " --output_type BIN >/dev/null 2>&1")
                            .c_str()),
            0);
  ASSERT_EQ(std::system((convert + binary.str() + " --output_path " + to_txt.str() +
                         " --output_type TXT >/dev/null 2>&1")
                            .c_str()),
            0);
  expect_same(m, read_reconstruction(to_bin.str()), 1e-12);
  expect_same(m, read_reconstruction(to_txt.str()), 1e-12);
}

TEST(ColmapModel, BinaryIsPreferredAndAnIncompleteFolderIsNamed) {
  const Reconstruction m = small_model();
  TempPath dir("_both");
  test::write_text_model(m, dir.str());
  test::write_binary_model(m, dir.str());
  EXPECT_NE(read_reconstruction(dir.str()).source.find("(binary)"), std::string::npos);
  std::filesystem::remove(dir.str() + "/points3D.bin");
  EXPECT_NE(read_reconstruction(dir.str()).source.find("(text)"), std::string::npos);
  std::filesystem::remove(dir.str() + "/images.txt");
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {dir.str(), "no complete COLMAP model", "points3D.bin", "images.txt"});
  TempPath parent("_sparse");
  test::write_text_model(m, parent.str() + "/0");
  expect_error_naming([&] { read_reconstruction(parent.str()); }, {"subfolder 0"});
  expect_error_naming([&] { read_reconstruction("/nonexistent/sparse/0"); },
                      {"/nonexistent/sparse/0", "does not exist"});
}

TEST(ColmapModel, RelativePoseMapsCameraZeroToCameraOne) {
  const Reconstruction m = small_model();
  const ColmapImage& a = m.images.at(1);
  const ColmapImage& b = m.images.at(3);
  const RelativePose p = relative_pose(a, b);
  const Eigen::Vector3d X(0.3, -1.2, 2.0);
  const Eigen::Vector3d X0 = a.R * X + a.t, X1 = b.R * X + b.t;
  EXPECT_LT((p.R * X0 + p.t - X1).norm(), 1e-12);
  EXPECT_LT((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

// A text model with one field of one record replaced; the error must name file, line and field.
struct TextCase {
  std::string file;
  std::string line_start;  // the record's line starts with this
  std::string replacement;
  std::vector<std::string> expected;
};

TEST(ColmapModelBadInput, TextRecordsNameFileLineAndField) {
  const Reconstruction m = small_model();
  const std::uint64_t point = m.points.begin()->first;
  const std::string p = std::to_string(point);
  const std::vector<TextCase> cases = {
      {"cameras.txt",
       "1 ",
       "1 FOV 640 480 500 320 240 0.1",
       {"cameras.txt", "line 3", "MODEL", "FOV", "OPENCV (4)"}},
      {"cameras.txt",
       "1 ",
       "1 PINHOLE 640 480 500 320 240",
       {"cameras.txt", "line 3", "PARAMS", "3 parameters"}},
      {"cameras.txt",
       "1 ",
       "1 PINHOLE 640 480 nan 500 320 240",
       {"cameras.txt", "line 3", "PARAMS[0]", "nan"}},
      {"cameras.txt", "1 ", "1 PINHOLE -640 480 500 500 320 240", {"cameras.txt", "WIDTH", "-640"}},
      {"images.txt",
       "2 ",
       "2 1 0 0 0 0 0 0 9 view1.png",
       {"images.txt", "line", "CAMERA_ID", "camera 9"}},
      {"images.txt", "2 ", "2 nan 0 0 0 0 0 0 1 view1.png", {"images.txt", "QW", "nan"}},
      {"images.txt",
       "2 ",
       "2 0 0 0 0 0 0 0 1 view1.png",
       {"images.txt", "QW..QZ", "not a rotation"}},
      {"images.txt", "2 ", "2 1 0 0 0 0 0 inf 1 view1.png", {"images.txt", "TZ", "inf"}},
      {"images.txt",
       "2 ",
       "2 1 0 0 0 0 0 0 1 view0.png",
       {"images.txt", "NAME", "both 'view0.png'"}},
      {"images.txt", "2 ", "1 1 0 0 0 0 0 0 1 view9.png", {"images.txt", "IMAGE_ID", "twice"}},
      {"points3D.txt",
       p,
       p + " 1 2 3 10 20 30 0.5 77 0 1 0",
       {"points3D.txt", "TRACK[0] IMAGE_ID", "image 77"}},
      {"points3D.txt", p, p + " 1 2 inf 10 20 30 0.5", {"points3D.txt", "field Z", "inf"}},
      {"points3D.txt", p, p + " 1 2 3 10 20 300 0.5", {"points3D.txt", "RGB", "300"}},
      {"points3D.txt",
       p,
       p + " 1 2 3 10 20 30 0.5 1 99999",
       {"points3D.txt", "POINT2D_IDX", "99999"}},
      {"points3D.txt", p, p + " 1 2 3 10 20 30 0.5 1", {"points3D.txt", "fields"}},
  };
  for (const TextCase& c : cases) {
    TempPath dir("_bad");
    test::write_text_model(m, dir.str());
    const std::string path = dir.str() + "/" + c.file;
    const int line = line_of(path, c.line_start);
    ASSERT_GT(line, 0) << c.line_start;
    replace_line(path, line, c.replacement);
    SCOPED_TRACE(c.replacement);
    std::vector<std::string> expected = c.expected;
    expected.push_back("line " + std::to_string(line));
    try {
      read_reconstruction(dir.str());
      ADD_FAILURE() << "expected an error";
    } catch (const Error& e) {
      for (const std::string& part : expected)
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
            << e.what() << " lacks " << part;
    }
  }
}

TEST(ColmapModelBadInput, TextReferencesAndTruncationAreNamed) {
  const Reconstruction m = small_model();
  TempPath dir("_ref");
  test::write_text_model(m, dir.str());
  const std::string images = dir.str() + "/images.txt", points = dir.str() + "/points3D.txt";
  // A point3D the images reference, removed: images.txt names the dangling reference.
  const std::string p = std::to_string(m.points.begin()->first);
  replace_line(points, line_of(points, p + " "), "# removed");
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {images, "POINT3D_ID", "references point3D " + p, "points3D.txt"});
  // The last image's POINTS2D line cut off.
  test::write_text_model(m, dir.str());
  std::string text = read(images);
  text.erase(text.find_last_of('\n', text.size() - 2) + 1);
  write(images, text);
  expect_error_naming([&] { read_reconstruction(dir.str()); }, {images, "no POINTS2D line"});
  // A track element whose point2D references another point3D.
  test::write_text_model(m, dir.str());
  const auto second = std::next(m.points.begin());
  const TrackElement e = second->second.track[0];
  const std::string q = std::to_string(m.points.begin()->first);
  replace_line(points, line_of(points, q + " "),
               q + " 1 2 3 10 20 30 0.5 " + std::to_string(e.image_id) + " " +
                   std::to_string(e.point2D_index));
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {points, "but that point2D references"});
  std::filesystem::remove(dir.str() + "/cameras.txt");
  expect_error_naming([&] { read_reconstruction(dir.str()); }, {"cameras.txt"});
}

TEST(ColmapModelBadInput, EveryTruncationOfABinaryFileIsAnErrorNamingTheRecord) {
  const Reconstruction m = test::synthetic_reconstruction(kCamera, 3, 10, 12);
  TempPath dir("_trunc");
  for (const char* file : {"cameras.bin", "images.bin", "points3D.bin"}) {
    test::write_binary_model(m, dir.str());
    const std::string path = dir.str() + "/" + file;
    const std::string whole = read(path);
    for (std::size_t length = 0; length < whole.size(); ++length) {
      write(path, whole.substr(0, length));
      try {
        read_reconstruction(dir.str());
        ADD_FAILURE() << file << " cut at " << length << " was read";
      } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_TRUE(what.find("record") != std::string::npos ||
                    what.find("header") != std::string::npos)
            << what;
      }
    }
    write(path, whole + "x");
    expect_error_naming([&] { read_reconstruction(dir.str()); }, {path, "1 bytes after"});
  }
}

TEST(ColmapModelBadInput, BinaryCountsModelIdsAndNonFiniteValuesAreChecked) {
  const Reconstruction m = small_model();
  TempPath dir("_bin_bad");
  test::write_binary_model(m, dir.str());
  const std::string cameras = dir.str() + "/cameras.bin", images = dir.str() + "/images.bin";
  const std::string cam_bytes = read(cameras), im_bytes = read(images);
  auto patch = [](std::string bytes, std::size_t at, auto value) {
    std::memcpy(bytes.data() + at, &value, sizeof(value));
    return bytes;
  };
  // An absurd number of cameras, then of points2D in image 0: refused before allocating.
  write(cameras, patch(cam_bytes, 0, std::uint64_t{1} << 60));
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {cameras, "header", "num_cameras", "bytes are left"});
  write(cameras, patch(cam_bytes, 12, std::int32_t{7}));  // after count (8) and camera_id (4)
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {cameras, "record 0 (camera 1)", "model_id", "7"});
  write(cameras, patch(cam_bytes, 32, std::numeric_limits<double>::infinity()));  // fx
  expect_error_naming([&] { read_reconstruction(dir.str()); }, {cameras, "record 0", "inf"});
  write(cameras, cam_bytes);
  const std::size_t name_end = im_bytes.find('\0', 8 + 4 + 56 + 4);
  write(images, patch(im_bytes, name_end + 1, std::uint64_t{1} << 61));
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {images, "record 0 (image 1)", "num_points2D"});
  write(images, patch(im_bytes, 8 + 4 + 56, std::uint32_t{42}));  // camera_id of image 1
  expect_error_naming([&] { read_reconstruction(dir.str()); },
                      {images, "record 0 (image 1)", "camera 42"});
}

}  // namespace
}  // namespace oanet
