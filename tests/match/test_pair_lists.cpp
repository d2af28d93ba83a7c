// Pairs made from a folder (host/match/pair_lists.h): the image files sorted by name, every pair
// (--exhaustive) or each image with its next K (--sequential K).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "base/error.h"
#include "host/match/pair_lists.h"
#include "tests/support/temp_path.h"

namespace oanet::test {
namespace {

std::vector<std::pair<std::string, std::string>> names(const std::vector<PairEntry>& pairs) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(pairs[i].line, static_cast<int>(i + 1));
    EXPECT_FALSE(pairs[i].has_intrinsics);
    EXPECT_FALSE(pairs[i].has_pose);
    out.emplace_back(pairs[i].image0, pairs[i].image1);
  }
  return out;
}

using Names = std::vector<std::pair<std::string, std::string>>;

TEST(PairLists, ExhaustiveIsEveryPairOnceInNameOrder) {
  EXPECT_EQ(names(exhaustive_pairs({"a", "b", "c", "d"})),
            (Names{{"a", "b"}, {"a", "c"}, {"a", "d"}, {"b", "c"}, {"b", "d"}, {"c", "d"}}));
  EXPECT_EQ(exhaustive_pairs(std::vector<std::string>(11, "x")).size(), 55u);
}

TEST(PairLists, SequentialPairsEachImageWithItsNextK) {
  EXPECT_EQ(names(sequential_pairs({"a", "b", "c", "d"}, 2)),
            (Names{{"a", "b"}, {"a", "c"}, {"b", "c"}, {"b", "d"}, {"c", "d"}}));
  EXPECT_EQ(names(sequential_pairs({"a", "b", "c"}, 1)), (Names{{"a", "b"}, {"b", "c"}}));
  // K beyond the list: every later image.
  EXPECT_EQ(sequential_pairs({"a", "b", "c"}, 10).size(), 3u);
  EXPECT_THROW(sequential_pairs({"a", "b"}, 0), Error);
}

TEST(PairLists, TheFolderIsListedSortedWithImagesOnly) {
  TempPath dir("");
  std::filesystem::create_directories(dir.str() + "/sub.jpg");  // a folder, not an image
  for (const char* name : {"b.JPG", "a.png", "c.tif", "notes.txt", "10.jpeg", "2.jpeg"})
    std::ofstream(dir.str() + "/" + name) << "x";
  EXPECT_EQ(list_images(dir.str()),
            (std::vector<std::string>{"10.jpeg", "2.jpeg", "a.png", "b.JPG", "c.tif"}));
  TempPath one("");
  std::filesystem::create_directories(one.str());
  std::ofstream(one.str() + "/a.png") << "x";
  EXPECT_THROW(list_images(one.str()), Error);
  EXPECT_THROW(list_images(one.str() + "/missing"), Error);
}

}  // namespace
}  // namespace oanet::test
