// host/match/intrinsics.h: K from fx, fy, cx, cy and its checks; "fx,fy,cx,cy" options; the two
// intrinsics file forms ("K0 …"/"K1 …"/"K …" lines, or one pairs-file line without the pose), with
// every error naming the file, the line or the field.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "host/match/intrinsics.h"
#include "tests/support/expect_error.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

const Intrinsics kK = {500, 0, 320, 0, 510, 240, 0, 0, 1};

std::string file_with(const TempPath& path, const std::string& text) {
  std::ofstream(path.str()) << text;
  return path.str();
}

TEST(Intrinsics, MakeIntrinsicsBuildsKAndRefusesBadFocalsNamingTheField) {
  EXPECT_EQ(make_intrinsics(500, 510, 320, 240, "K0"), kK);
  expect_error_naming([] { make_intrinsics(0, 510, 320, 240, "K0"); }, {"K0", "field fx", "> 0"});
  expect_error_naming([] { make_intrinsics(500, -1, 320, 240, "K1"); }, {"K1", "field fy"});
  expect_error_naming([] { make_intrinsics(500, 510, NAN, 240, "K1"); }, {"K1", "finite"});
  expect_error_naming([] { make_intrinsics(INFINITY, 510, 320, 240, "K0"); }, {"field fx"});
}

TEST(Intrinsics, OptionTakesFourCommaSeparatedNumbers) {
  EXPECT_EQ(parse_intrinsics_option("500,510,320,240", "--K0"), kK);
  expect_error_naming([] { parse_intrinsics_option("500,510,320", "--K0"); },
                      {"--K0 '500,510,320'", "3 values, expected 4"});
  expect_error_naming([] { parse_intrinsics_option("500,510,320,", "--K1"); }, {"--K1", "cy"});
  expect_error_naming([] { parse_intrinsics_option("500,x,320,240", "--K1"); }, {"--K1", "fy"});
}

TEST(Intrinsics, KeyLinesGiveBothImagesOrOneForBoth) {
  TempPath path(".txt");
  const CameraPair both =
      read_intrinsics_file(file_with(path, "# camera\nK0 500 510 320 240\nK1 600 600 300 200\n"));
  EXPECT_EQ(both.K0, kK);
  EXPECT_EQ(both.K1, (Intrinsics{600, 0, 300, 0, 600, 200, 0, 0, 1}));
  const CameraPair shared = read_intrinsics_file(file_with(path, "K 500 510 320 240\n"));
  EXPECT_EQ(shared.K0, kK);
  EXPECT_EQ(shared.K1, kK);
}

TEST(Intrinsics, KeyLineErrorsNameTheFileAndLine) {
  TempPath path(".txt");
  const std::string p = path.str();
  expect_error_naming([&] { read_intrinsics_file(file_with(path, "K0 500 510 320 240\n")); },
                      {p, "K1 is missing"});
  expect_error_naming(
      [&] { read_intrinsics_file(file_with(path, "K0 500 510 320 240\nK0 1 1 0 0\n")); },
      {p + ", line 2", "K0 is given twice"});
  expect_error_naming(
      [&] { read_intrinsics_file(file_with(path, "K0 500 510 320 240\nK2 1 1 0 0\n")); },
      {p + ", line 2", "'K2' is not K, K0 or K1"});
  expect_error_naming([&] { read_intrinsics_file(file_with(path, "K 500 0 320 240\n")); },
                      {p + ", line 1", "field fy"});
  expect_error_naming([&] { read_intrinsics_file(file_with(path, "# nothing\n\n")); },
                      {p, "no intrinsics"});
  expect_error_naming([&] { read_intrinsics_file(p + ".absent"); },
                      {p + ".absent", "check the path"});
}

TEST(Intrinsics, APairsLineWithoutThePoseGivesItsIntrinsics) {
  TempPath path(".txt");
  const std::string K0 = "500 0 320 0 510 240 0 0 1", K1 = "600 0 300 0 600 200 0 0 1";
  const CameraPair pair =
      read_intrinsics_file(file_with(path, "a.png b.png 0 0 " + K0 + " " + K1 + "\n"));
  EXPECT_EQ(pair.K0, kK);
  EXPECT_EQ(pair.K1, (Intrinsics{600, 0, 300, 0, 600, 200, 0, 0, 1}));
  expect_error_naming([&] { read_intrinsics_file(file_with(path, "a.png b.png\n")); },
                      {path.str() + ", line 1", "the line has no intrinsics"});
  expect_error_naming([&] { read_intrinsics_file(file_with(path, "a.png b.png 0 0\n")); },
                      {path.str() + ", line 1", "4 fields"});
}

}  // namespace
}  // namespace oanet::test
