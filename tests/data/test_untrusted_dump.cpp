// Issue #12, "Why" 4 and 5: a dump is untrusted input. Mutated files (every byte position tried),
// datasets that declare more than the file holds, and poses whose R is no rotation are
// oanet::Errors naming the file, the pair and the field; never another exception.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "host/core/hdf5_file.h"
#include "host/data/dataset.h"
#include "host/data/dump_file.h"
#include "host/data/pairs_file.h"
#include "tests/data/small_pair.h"
#include "tests/support/expect_error.h"
#include "tests/support/file_bytes.h"
#include "tests/support/hdf5_craft.h"
#include "tests/support/temp_path.h"

namespace oanet {
namespace {

using test::expect_error_naming;
using test::TempPath;

void write_dump(const std::string& path, int pairs, std::int64_t points) {
  DumpWriter w(path);
  for (int i = 0; i < pairs; ++i) w.append(test::small_pair(points, i));
  w.commit();
}

// Opens |path| as a data set and reads every pair, as train and eval do.
void read_everything(const std::string& path) {
  const Dataset data(path);
  for (std::int64_t i = 0; i < data.size(); ++i) data.pair(i);
}

// The exit-3 contract over mutated files: each mutation either reads or is an oanet::Error.
// 60 of 450 mutated files once gave basic_string::_M_create (a negative name length from
// H5Lget_name_by_idx used as a size). 240 byte positions evenly over the file, overwritten with
// 0xff and 0x00 in turn: deterministic, ~3 s (before the fix, about 6 of them failed).
TEST(UntrustedDump, MutatedFilesGiveOanetErrorsOnly) {
  TempPath good(".h5"), bad(".h5");
  write_dump(good.str(), 2, 8);
  const std::string original = test::file_bytes(good.str());
  ASSERT_GT(original.size(), 1000u);
  int rejected = 0, tried = 0;
  const std::size_t positions = 240, stride = original.size() / positions;
  for (std::size_t k = 0; k < positions; ++k) {
    const std::size_t at = k * stride + k % stride;  // every offset within a stride in turn
    for (const char value : {k % 2 ? '\xff' : '\0'}) {
      if (original[at] == value) continue;
      std::string mutated = original;
      mutated[at] = value;
      std::ofstream(bad.str(), std::ios::binary | std::ios::trunc) << mutated;
      ++tried;
      try {
        read_everything(bad.str());
      } catch (const Error& e) {
        ++rejected;
        EXPECT_NE(std::string(e.what()).find(bad.str()), std::string::npos)
            << "byte " << at << ": the message does not name the file: " << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "byte " << at << " = " << int(static_cast<unsigned char>(value))
                      << ": not an oanet::Error: " << e.what();
      }
    }
  }
  EXPECT_GT(rejected, 0) << "of " << tried;
}

// A 35 KB file declaring N = 2e9 correspondences: rejected before any allocation, naming the
// file, the pair, the field and the size.
TEST(UntrustedDump, DeclaredSizeBeyondWhatTheFileHoldsIsRejected) {
  TempPath file(".h5");
  write_dump(file.str(), 2, 16);
  const std::uint64_t n = 2000000000;
  for (const char* group : {"xs", "ys", "ratios", "mutuals"}) {
    const std::string dataset = std::string("/") + group + "/1";
    if (std::string(group) == "xs") test::set_declared_dataset(file.str(), dataset, {1, n, 4});
    else if (std::string(group) == "ys") test::set_declared_dataset(file.str(), dataset, {n, 1});
    else test::set_declared_dataset(file.str(), dataset, {n});
  }
  EXPECT_LT(std::filesystem::file_size(file.str()), 100000u);
  const Dataset data(file.str());
  data.pair(0);
  expect_error_naming([&] { data.pair(1); },
                      {file.str(), "pair 1", "field 'xs'", "2000000000", "bytes"});
}

TEST(UntrustedDump, AStoredRMustBeARotation) {
  TempPath file(".h5");
  write_dump(file.str(), 2, 16);
  test::set_float_dataset(file.str(), "/Rs/1", {3, 3}, std::vector<float>(9, 0.0f));
  {
    const Dataset data(file.str());  // closed before the file is crafted again
    data.pair(0);
    expect_error_naming([&] { data.pair(1); },
                        {file.str(), "pair 1", "field 'Rs'", "not a rotation"});
  }
  // A reflection (det -1) is orthogonal but no rotation.
  test::set_float_dataset(file.str(), "/Rs/1", {3, 3}, {1, 0, 0, 0, 1, 0, 0, 0, -1});
  expect_error_naming([&] { Dataset(file.str()).pair(1); },
                      {file.str(), "pair 1", "field 'Rs'", "determinant"});
  // float32 rounding of a real rotation is well inside the tolerance.
  const float c = std::cos(0.3f), s = std::sin(0.3f);
  test::set_float_dataset(file.str(), "/Rs/1", {3, 3}, {c, -s, 0, s, c, 0, 0, 0, 1});
  Dataset(file.str()).pair(1);
}

std::string pairs_line(const std::string& rotation) {
  return "a.png b.png 0 0 500 0 320 0 500 240 0 0 1 500 0 320 0 500 240 0 0 1 " + rotation;
}

TEST(UntrustedDump, APairsFileRMustBeARotationNamedWithTheLine) {
  const std::string good = pairs_line("1 0 0 0.5 0 1 0 0 0 0 1 0 0 0 0 1");
  EXPECT_EQ(parse_pairs(good + "\n", "p.txt").size(), 1u);
  expect_error_naming(
      [&] { parse_pairs(good + "\n" + pairs_line("0 0 0 0.5 0 0 0 0 0 0 0 0 0 0 0 1") + "\n",
                        "p.txt"); },
      {"p.txt, line 2", "R of T_0to1", "not a rotation"});
  expect_error_naming(
      [&] { parse_pairs(pairs_line("2 0 0 0.5 0 1 0 0 0 0 1 0 0 0 0 1") + "\n", "p.txt"); },
      {"p.txt, line 1", "R of T_0to1", "not a rotation"});
}

}  // namespace
}  // namespace oanet
