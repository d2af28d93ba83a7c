#include "host/data/pairs_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/error.h"
#include "host/data/rotation_check.h"

namespace oanet {
namespace {

template <std::size_t K>
std::array<double, K> numbers(const std::vector<std::string>& tok, int first,
                              const std::string& where) {
  std::array<double, K> a{};
  for (std::size_t i = 0; i < K; ++i)
    a[i] = parse_finite_number(tok[first + i], where, std::to_string(first + i));
  return a;
}

void check_intrinsics(const std::array<double, 9>& K, const char* name, const std::string& where) {
  OANET_CHECK(K[0] != 0 && K[4] != 0 && K[3] == 0 && K[6] == 0 && K[7] == 0 && K[8] == 1, where,
              ": ", name,
              " is not an intrinsics matrix [fx s cx; 0 fy cy; 0 0 1] with fx, fy != 0");
}

// name0 name1 rot0 rot1 K0 K1: the first kPairsFileTokensWithoutPose fields of a line.
PairEntry parse_names_and_intrinsics(const std::vector<std::string>& tok, const std::string& where,
                                     int line) {
  PairEntry e;
  e.line = line;
  e.image0 = tok[0];
  e.image1 = tok[1];
  for (int i = 2; i < 4; ++i)
    OANET_CHECK(parse_finite_number(tok[i], where, std::to_string(i)) == 0, where, ": field ", i,
                " (EXIF rotation) is ", tok[i],
                "; only 0 is supported: rotate the image and its K first");
  e.K0 = numbers<9>(tok, 4, where);
  e.K1 = numbers<9>(tok, 13, where);
  check_intrinsics(e.K0, "K0 (fields 4-12)", where);
  check_intrinsics(e.K1, "K1 (fields 13-21)", where);
  e.has_pose = false;
  return e;
}

PairEntry parse_line(const std::vector<std::string>& tok, const std::string& where, int line) {
  PairEntry e = parse_names_and_intrinsics(tok, where, line);
  const std::array<double, 16> T = numbers<16>(tok, 22, where);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) e.R[r * 3 + c] = T[r * 4 + c];
    e.t[r] = T[r * 4 + 3];
  }
  const std::string why = why_not_a_rotation(e.R);
  OANET_CHECK(why.empty(), where, ": R of T_0to1 (fields 22-24, 26-28, 30-32) is ", why);
  e.has_pose = true;
  return e;
}

PairEntry parse_line_without_ground_truth(const std::vector<std::string>& tok,
                                          const std::string& where, int line) {
  const auto n = static_cast<int>(tok.size());
  if (n == kPairsFileTokens) return parse_line(tok, where, line);
  if (n == kPairsFileTokensWithoutPose) return parse_names_and_intrinsics(tok, where, line);
  OANET_CHECK(n == kPairsFileTokensNamesOnly, where, ": ", n, " fields, expected ",
              kPairsFileTokensNamesOnly, " (name0 name1), ", kPairsFileTokensWithoutPose,
              " (name0 name1 rot0 rot1 K0 K1) or ", kPairsFileTokens,
              " (… and T_0to1 as 16 numbers)");
  PairEntry e;
  e.line = line;
  e.image0 = tok[0];
  e.image1 = tok[1];
  e.has_intrinsics = false;
  e.has_pose = false;
  return e;
}

using LineParser = PairEntry (*)(const std::vector<std::string>&, const std::string&, int);

std::vector<PairEntry> parse_lines(const std::string& text, const std::string& path,
                                   LineParser parse) {
  std::vector<PairEntry> pairs;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::vector<std::string> tok;
    for (std::string s; fields >> s;) tok.push_back(s);
    if (tok.empty() || tok[0][0] == '#') continue;
    pairs.push_back(parse(tok, path + ", line " + std::to_string(number), number));
  }
  OANET_CHECK(!pairs.empty(), path, ": no pairs in the file");
  return pairs;
}

PairEntry parse_full_line(const std::vector<std::string>& tok, const std::string& where, int line) {
  OANET_CHECK(static_cast<int>(tok.size()) == kPairsFileTokens, where, ": ", tok.size(),
              " fields, expected ", kPairsFileTokens,
              " (name0 name1 rot0 rot1, K0 and K1 as 9 numbers each, T_0to1 as 16 numbers)");
  return parse_line(tok, where, line);
}

std::string read_text(const std::string& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  OANET_CHECK(!std::filesystem::exists(status) || std::filesystem::is_regular_file(status),
              "the pairs file '", path, "' is ",
              std::filesystem::is_directory(status) ? "a folder" : "not a regular file",
              ": give the text file of pairs, one line each");
  std::ifstream in(path);
  OANET_CHECK(in.good(), "cannot read the pairs file '", path, "': check the path");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

double parse_finite_number(const std::string& token, const std::string& where,
                           const std::string& field) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(token, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  OANET_CHECK(!token.empty() && used == token.size() && std::isfinite(v), where, ": field ", field,
              " '", token, "' is not a finite number");
  return v;
}

std::vector<PairEntry> parse_pairs(const std::string& text, const std::string& path) {
  return parse_lines(text, path, parse_full_line);
}

std::vector<PairEntry> read_pairs_file(const std::string& path) {
  return parse_pairs(read_text(path), path);
}

std::vector<PairEntry> parse_pairs_without_ground_truth(const std::string& text,
                                                        const std::string& path) {
  return parse_lines(text, path, parse_line_without_ground_truth);
}

std::vector<PairEntry> read_pairs_file_without_ground_truth(const std::string& path) {
  return parse_pairs_without_ground_truth(read_text(path), path);
}

std::string format_pair_line(const PairEntry& e) {
  std::ostringstream o;
  o.precision(17);
  o << e.image0 << " " << e.image1 << " 0 0";
  for (const auto* K : {&e.K0, &e.K1})
    for (double v : *K) o << " " << v;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) o << " " << e.R[static_cast<std::size_t>(r * 3 + c)];
    o << " " << e.t[static_cast<std::size_t>(r)];
  }
  o << " 0 0 0 1\n";
  return o.str();
}

}  // namespace oanet
