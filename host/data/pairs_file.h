// Pairs files with ground truth in the SuperGlue `*_pairs_with_gt.txt` format (../shared/data):
// one pair per line, 38 whitespace-separated tokens — name0 name1 rot0 rot1 K0(9) K1(9)
// T_0to1(16), all row-major; T_0to1 maps camera-0 coordinates to camera-1 coordinates.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace oanet {

inline constexpr int kPairsFileTokens = 38;
// `oanet match --pairs` also takes lines without the pose (name0 name1 rot0 rot1 K0 K1) and lines
// with the two names alone (no intrinsics: fundamental mode).
inline constexpr int kPairsFileTokensWithoutPose = 22;
inline constexpr int kPairsFileTokensNamesOnly = 2;

struct PairEntry {
  std::string image0, image1;        // relative to the images folder
  std::array<double, 9> K0{}, K1{};  // absolute intrinsics (pixels), row-major
  std::array<double, 9> R{};         // rotation of T_0to1, row-major
  std::array<double, 3> t{};         // translation of T_0to1 (any unit)
  int line = 0;                      // 1-based line in the file
  bool has_intrinsics = true;        // false: K0, K1 unknown (a names-only line)
  bool has_pose = true;              // false: R, t unknown (no ground truth on the line)
};

// Parses |text| (the content of |path|, named in errors). Blank lines and lines starting with '#'
// are skipped. Errors name the file and the line: a wrong number of fields, a token that is not a
// number, a non-zero EXIF rotation (not supported: rotate the image and K first), a K that cannot
// be inverted.
// |token| as a finite number; otherwise an oanet::Error "<where>: field <field> '<token>' is not
// a finite number" (pairs files, intrinsics strings and files).
double parse_finite_number(const std::string& token, const std::string& where,
                           const std::string& field);

std::vector<PairEntry> parse_pairs(const std::string& text, const std::string& path);

// Reads and parses |path|; a file that cannot be read is an oanet::Error naming it.
std::vector<PairEntry> read_pairs_file(const std::string& path);

// As parse_pairs, but each line may also have kPairsFileTokensWithoutPose or
// kPairsFileTokensNamesOnly fields (has_pose / has_intrinsics say what it had).
std::vector<PairEntry> parse_pairs_without_ground_truth(const std::string& text,
                                                        const std::string& path);
std::vector<PairEntry> read_pairs_file_without_ground_truth(const std::string& path);

// One line of the 38-token format (with its newline) that parse_pairs reads back to |entry|'s
// names, K0, K1, R and t (17 significant digits: exact in double; rotations 0).
std::string format_pair_line(const PairEntry& entry);

}  // namespace oanet
