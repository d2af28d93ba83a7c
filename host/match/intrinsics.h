// The intrinsics `oanet match` and oanet::Matcher take: "fx,fy,cx,cy" on the command line, or a
// file — a pairs-file line without the pose (name0 name1 rot0 rot1 K0(9) K1(9)) or lines
// "K0 fx fy cx cy" and "K1 fx fy cx cy" ("K fx fy cx cy" for both images).
#pragma once
#include <array>
#include <string>

namespace oanet {

using Intrinsics = std::array<double, 9>;  // [fx 0 cx; 0 fy cy; 0 0 1], row-major, pixels

struct CameraPair {
  Intrinsics K0{}, K1{};
};

// K from fx, fy, cx, cy. Throws oanet::Error naming |where| when fx or fy is not positive or a
// value is not finite.
Intrinsics make_intrinsics(double fx, double fy, double cx, double cy, const std::string& where);

// "fx,fy,cx,cy" (4 comma-separated numbers) given to |option| (named in errors with the field).
Intrinsics parse_intrinsics_option(const std::string& text, const std::string& option);

// Reads |path| in either form above. Errors name the file, the line and the field.
CameraPair read_intrinsics_file(const std::string& path);

}  // namespace oanet
