// The published dump layout: round trip, and every kind of bad file gives an oanet::Error that
// names the file, the pair and the field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "host/core/hdf5_file.h"
#include "host/data/dataset.h"
#include "host/data/dump_file.h"
#include "tests/data/small_pair.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::small_pair;
using test::TempPath;

void write_pairs(const std::string& path, int count, std::int64_t points = 64) {
  DumpWriter w(path);
  for (int i = 0; i < count; ++i) w.append(small_pair(points, i));
  w.commit();
}

TEST(DumpFile, RoundTripIsExactAndUsesThePublishedLayout) {
  TempPath file(".h5");
  const PairRecord a = small_pair(64, 0), b = small_pair(40, 1);
  {
    DumpWriter w(file.str());
    w.append(a);
    w.append(b);
    w.commit();
  }
  Hdf5File f(file.str(), Hdf5File::Mode::kRead);
  EXPECT_EQ(f.list("/").size(), kDumpGroups.size());
  EXPECT_EQ(f.shape("/xs/1"), (std::vector<std::int64_t>{1, 40, 4}));
  EXPECT_EQ(f.shape("/ys/0"), (std::vector<std::int64_t>{64, 1}));
  EXPECT_EQ(f.shape("/Rs/0"), (std::vector<std::int64_t>{3, 3}));
  EXPECT_EQ(f.shape("/ts/0"), (std::vector<std::int64_t>{3, 1}));
  EXPECT_EQ(f.shape("/ratios/0"), (std::vector<std::int64_t>{64}));
  EXPECT_EQ(f.shape("/cx1s/0"), (std::vector<std::int64_t>{1}));
  EXPECT_EQ(f.shape("/f2s/0"), (std::vector<std::int64_t>{1, 2}));
  ASSERT_EQ(dump_pair_count(f), 2);
  const PairRecord back = read_pair_record(f, 1);
  // float32 stored and read back: bit-exact.
  EXPECT_EQ(back.points, b.points);
  EXPECT_EQ(back.xs, b.xs);
  EXPECT_EQ(back.ys, b.ys);
  EXPECT_EQ(back.R, b.R);
  EXPECT_EQ(back.t, b.t);
  EXPECT_EQ(back.ratios, b.ratios);
  EXPECT_EQ(back.mutuals, b.mutuals);
  EXPECT_EQ(back.cx1, b.cx1);
  EXPECT_EQ(back.cy2, b.cy2);
  EXPECT_EQ(back.f1, b.f1);
  EXPECT_EQ(back.f2, b.f2);
}

TEST(DumpFile, UncommittedWriterLeavesTheOldDumpAndNoTemporary) {
  TempPath file(".h5");
  write_pairs(file.str(), 2);
  {
    DumpWriter w(file.str());
    w.append(small_pair(64, 5));
  }  // a failure before commit()
  EXPECT_EQ(Dataset(file.str()).size(), 2);
  EXPECT_FALSE(std::filesystem::exists(file.str() + ".tmp"));
}

TEST(DumpFile, AcceptsTheOtherShapesThePublishedLoaderAccepts) {
  TempPath file(".h5");
  write_pairs(file.str(), 1);
  const PairRecord p = small_pair(64, 0);
  {
    Hdf5File f(file.str(), Hdf5File::Mode::kReadWrite);
    std::vector<float> ys2(2 * 64, -1.f);  // CNe's N×2 labels: column 0 is the episym label
    for (int i = 0; i < 64; ++i) ys2[2 * i] = p.ys[i];
    f.write("/ys/0", ys2.data(), {64, 2});
    f.write("/f1s/0", p.f1.data(), {2});
    f.write("/ts/0", p.t.data(), {3});
  }
  Hdf5File f(file.str(), Hdf5File::Mode::kRead);
  const PairRecord back = read_pair_record(f, 0);
  EXPECT_EQ(back.ys, p.ys);
  EXPECT_EQ(back.f1, p.f1);
  EXPECT_EQ(back.t, p.t);
}

TEST(DumpFileBadInput, MissingGroupIsNamed) {
  TempPath file(".h5");
  const PairRecord p = small_pair();
  {
    Hdf5File f(file.str(), Hdf5File::Mode::kTruncate);
    f.write("/xs/0", p.xs.data(), {1, p.points, 4});
    f.write("/ys/0", p.ys.data(), {p.points, 1});
    f.close();
  }
  expect_error_naming([&] { Dataset d(file.str()); }, {file.str(), "'Rs'", "missing"});
  Hdf5File f(file.str(), Hdf5File::Mode::kRead);
  expect_error_naming([&] { read_pair_record(f, 0); }, {file.str(), "pair 0", "'Rs'"});
}

TEST(DumpFileBadInput, GroupsWithDifferentPairCountsAreNamed) {
  TempPath file(".h5");
  write_pairs(file.str(), 2);
  {
    Hdf5File f(file.str(), Hdf5File::Mode::kReadWrite);
    const PairRecord p = small_pair();
    f.write("/xs/2", p.xs.data(), {1, p.points, 4});
  }
  expect_error_naming([&] { Dataset d(file.str()); }, {file.str(), "'ys'", "2 pairs", "3"});
}

TEST(DumpFileBadInput, WrongShapesAreNamed) {
  TempPath file(".h5");
  write_pairs(file.str(), 3);
  {
    Hdf5File f(file.str(), Hdf5File::Mode::kReadWrite);
    std::vector<float> v(64 * 3, 0.f);
    f.write("/xs/0", v.data(), {1, 64, 3});
    f.write("/Rs/1", v.data(), {3, 2});
    f.write("/ratios/2", v.data(), {63});
  }
  Dataset d(file.str());
  expect_error_naming([&] { d.pair(0); }, {file.str(), "pair 0", "'xs'", "1x64x3", "1xNx4"});
  expect_error_naming([&] { d.pair(1); }, {file.str(), "pair 1", "'Rs'", "3x2", "3x3"});
  expect_error_naming([&] { d.pair(2); }, {file.str(), "pair 2", "'ratios'", "63"});
}

TEST(DumpFileBadInput, NanAndInfCoordinatesAreNamed) {
  TempPath file(".h5");
  write_pairs(file.str(), 2);
  {
    Hdf5File f(file.str(), Hdf5File::Mode::kReadWrite);
    PairRecord p = small_pair(64, 0);
    p.xs[4 * 5 + 2] = std::numeric_limits<float>::quiet_NaN();
    f.write("/xs/0", p.xs.data(), {1, 64, 4});
    PairRecord q = small_pair(64, 1);
    q.xs[7] = std::numeric_limits<float>::infinity();
    f.write("/xs/1", q.xs.data(), {1, 64, 4});
  }
  Dataset d(file.str());
  expect_error_naming([&] { d.pair(0); }, {file.str(), "pair 0", "'xs'", "element 22", "nan"});
  expect_error_naming([&] { d.pair(1); }, {file.str(), "pair 1", "'xs'", "element 7", "inf"});
}

TEST(DumpFileBadInput, FewerThanEightCorrespondencesIsNamed) {
  TempPath file(".h5");
  write_pairs(file.str(), 1);
  {
    Hdf5File f(file.str(), Hdf5File::Mode::kReadWrite);
    const PairRecord p = small_pair(64, 0);
    f.write("/xs/0", p.xs.data(), {1, 7, 4});
  }
  Dataset d(file.str());
  expect_error_naming([&] { d.pair(0); }, {file.str(), "pair 0", "'xs'", "only 7", "8"});
  // The writer refuses to create such a pair in the first place.
  TempPath other(".h5");
  DumpWriter w(other.str());
  PairRecord tiny = small_pair(64, 0);
  tiny.points = 7;
  expect_error_naming([&] { w.append(tiny); }, {other.str(), "pair 0", "7 correspondences"});
}

TEST(DumpFileBadInput, EmptyAndTruncatedFilesAreNamed) {
  TempPath empty(".h5");
  { std::ofstream(empty.str()).flush(); }
  expect_error_naming([&] { Dataset d(empty.str()); }, {empty.str(), "not an HDF5 file"});

  TempPath missing(".h5");
  expect_error_naming([&] { Dataset d(missing.str()); }, {missing.str(), "does not exist"});

  TempPath truncated(".h5");
  write_pairs(truncated.str(), 4, 200);
  std::filesystem::resize_file(truncated.str(), std::filesystem::file_size(truncated.str()) / 2);
  // Depending on where the cut falls HDF5 fails at open or at the first read of a cut dataset;
  // either way the error names the file.
  expect_error_naming(
      [&] {
        Dataset d(truncated.str());
        for (std::int64_t i = 0; i < d.size(); ++i) d.pair(i);
      },
      {truncated.str()});
}

TEST(DumpFileBadInput, OutOfRangePairIsNamed) {
  TempPath file(".h5");
  write_pairs(file.str(), 2);
  Dataset d(file.str());
  expect_error_naming([&] { d.pair(2); }, {file.str(), "pair 2", "2 pairs"});
}

}  // namespace
}  // namespace oanet
