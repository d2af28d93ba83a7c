#include "host/match/intrinsics.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "base/error.h"
#include "host/data/pairs_file.h"

namespace oanet {
namespace {

constexpr const char* kFieldNames[4] = {"fx", "fy", "cx", "cy"};

Intrinsics from_fields(const std::vector<std::string>& fields, const std::string& where) {
  OANET_CHECK(fields.size() == 4, where, ": ", fields.size(),
              " values, expected 4 (fx, fy, cx, cy in pixels)");
  double v[4];
  for (int i = 0; i < 4; ++i)
    v[i] = parse_finite_number(fields[static_cast<std::size_t>(i)], where, kFieldNames[i]);
  return make_intrinsics(v[0], v[1], v[2], v[3], where);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.push_back("");
  return parts;
}

// "K0 fx fy cx cy" / "K1 …" / "K …" lines.
CameraPair read_key_lines(const std::vector<std::vector<std::string>>& lines,
                          const std::vector<int>& numbers, const std::string& path) {
  std::optional<Intrinsics> K0, K1;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string where = path + ", line " + std::to_string(numbers[i]);
    const std::string& key = lines[i][0];
    OANET_CHECK(key == "K" || key == "K0" || key == "K1", where, ": '", key,
                "' is not K, K0 or K1 (lines are 'K0 fx fy cx cy' and 'K1 fx fy cx cy')");
    const Intrinsics K = from_fields({lines[i].begin() + 1, lines[i].end()}, where);
    OANET_CHECK(!(key != "K1" && K0) && !(key != "K0" && K1), where, ": ", key, " is given twice");
    if (key != "K1") K0 = K;
    if (key != "K0") K1 = K;
  }
  OANET_CHECK(K0 && K1, path, ": ", K0 ? "K1" : "K0",
              " is missing (give 'K0 fx fy cx cy' and 'K1 fx fy cx cy', or 'K fx fy cx cy' for "
              "both)");
  return {*K0, *K1};
}

}  // namespace

Intrinsics make_intrinsics(double fx, double fy, double cx, double cy, const std::string& where) {
  OANET_CHECK(std::isfinite(fx) && fx > 0, where, ": field fx is ", fx, ", it must be > 0");
  OANET_CHECK(std::isfinite(fy) && fy > 0, where, ": field fy is ", fy, ", it must be > 0");
  OANET_CHECK(std::isfinite(cx) && std::isfinite(cy), where, ": cx and cy must be finite");
  return {fx, 0, cx, 0, fy, cy, 0, 0, 1};
}

void check_intrinsics_for_image(const Intrinsics& K, int width, int height,
                                const std::string& which, const std::string& name) {
  const std::string where =
      detail::concat("the intrinsics ", which, " of image '", name, "' (", width, "x", height, ")");
  for (double v : K) OANET_CHECK(std::isfinite(v), where, ": a value is ", v, ", not finite");
  OANET_CHECK(K[3] == 0 && K[6] == 0 && K[7] == 0 && K[8] == 1, where,
              ": not a camera matrix [fx s cx; 0 fy cy; 0 0 1] (row 3 is ", K[6], " ", K[7], " ",
              K[8], ", row 2 starts with ", K[3], ")");
  const double side = std::max(width, height);
  for (const auto& [field, f] : {std::pair{"fx", K[0]}, std::pair{"fy", K[4]}})
    OANET_CHECK(f > 0 && f <= kMaxFocalSides * side, where, ": ", field, " is ", f,
                " pixels; it must be positive and at most ", kMaxFocalSides,
                " times the longer side: give the focal length in pixels of this image");
  for (const auto& [field, c, size] :
       {std::tuple{"cx", K[2], double(width)}, std::tuple{"cy", K[5], double(height)}})
    OANET_CHECK(c >= -kPrincipalPointSides * size && c <= (1 + kPrincipalPointSides) * size, where,
                ": ", field, " is ", c, " pixels, more than ", kPrincipalPointSides,
                " image sizes outside the image: give the principal point in pixels of this image "
                "(near its centre, ",
                size / 2, ")");
}

Intrinsics parse_intrinsics_option(const std::string& text, const std::string& option) {
  return from_fields(split(text, ','), option + " '" + text + "'");
}

CameraPair read_intrinsics_file(const std::string& path) {
  std::ifstream in(path);
  OANET_CHECK(in.good(), "cannot read the intrinsics file '", path, "': check the path");
  std::stringstream text;
  text << in.rdbuf();
  std::vector<std::vector<std::string>> lines;
  std::vector<int> numbers;
  std::istringstream stream(text.str());
  std::string line;
  for (int number = 1; std::getline(stream, line); ++number) {
    std::istringstream fields(line);
    std::vector<std::string> tok;
    for (std::string s; fields >> s;) tok.push_back(s);
    if (tok.empty() || tok[0][0] == '#') continue;
    lines.push_back(tok);
    numbers.push_back(number);
  }
  OANET_CHECK(!lines.empty(), path, ": no intrinsics in the file");
  if (lines[0][0].rfind('K', 0) == 0 && lines[0][0].size() <= 2)
    return read_key_lines(lines, numbers, path);
  const std::vector<PairEntry> pairs = parse_pairs_without_ground_truth(text.str(), path);
  OANET_CHECK(pairs.size() == 1, path, ": ", pairs.size(),
              " pairs lines, an intrinsics file holds one (use --pairs for many pairs)");
  OANET_CHECK(pairs[0].has_intrinsics, path, ", line ", pairs[0].line,
              ": the line has no intrinsics (name0 name1 rot0 rot1 K0(9) K1(9) expected)");
  return {pairs[0].K0, pairs[0].K1};
}

}  // namespace oanet
