#include "host/match/pair_lists.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>

#include "base/error.h"

namespace oanet {
namespace {

bool is_image_name(const std::filesystem::path& path) {
  static constexpr std::array<const char*, 10> kExtensions = {
      ".jpg", ".jpeg", ".png", ".tif", ".tiff", ".bmp", ".webp", ".ppm", ".pgm", ".pnm"};
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(kExtensions.begin(), kExtensions.end(), extension) != kExtensions.end();
}

// A names-only entry (no intrinsics, no pose); |line| numbers the pair from 1 (the report names).
PairEntry entry(const std::string& a, const std::string& b, std::size_t line) {
  PairEntry e;
  e.image0 = a;
  e.image1 = b;
  e.line = static_cast<int>(line);
  e.has_intrinsics = false;
  e.has_pose = false;
  return e;
}

}  // namespace

std::vector<std::string> list_images(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::directory_iterator it(folder, error);
  OANET_CHECK(!error, "--images '", folder, "' cannot be listed (", error.message(),
              "): give a folder of images");
  std::vector<std::string> names;
  for (const fs::directory_entry& e : it)
    if (e.is_regular_file(error) && is_image_name(e.path()))
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  OANET_CHECK(names.size() >= 2, "--images '", folder, "' holds ", names.size(),
              " image files (.jpg, .png, .tif, ...), at least 2 are needed to make pairs");
  return names;
}

std::vector<PairEntry> exhaustive_pairs(const std::vector<std::string>& names) {
  std::vector<PairEntry> pairs;
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size(); ++j)
      pairs.push_back(entry(names[i], names[j], pairs.size() + 1));
  return pairs;
}

std::vector<PairEntry> sequential_pairs(const std::vector<std::string>& names, int k) {
  OANET_CHECK(k >= 1, "--sequential ", k, ": each image is paired with its next K images, K >= 1");
  std::vector<PairEntry> pairs;
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size() && j <= i + static_cast<std::size_t>(k); ++j)
      pairs.push_back(entry(names[i], names[j], pairs.size() + 1));
  return pairs;
}

}  // namespace oanet
