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

// Intrinsics beyond these give a confident pose with no inliers (a focal of 1e38, a principal
// point at 1e30 or -1e9): a focal at most kMaxFocalSides times the image's longer side (a field of
// view above 0.6°), the principal point at most kPrincipalPointSides image sizes outside the image.
inline constexpr double kMaxFocalSides = 100, kPrincipalPointSides = 2;

// Throws oanet::Error naming |which| ("K0") and the image |name| unless |K| is a camera matrix
// [fx s cx; 0 fy cy; 0 0 1] with finite fx, fy > 0 within the bounds above for a |width| x
// |height| image.
void check_intrinsics_for_image(const Intrinsics& K, int width, int height,
                                const std::string& which, const std::string& name);

// "fx,fy,cx,cy" (4 comma-separated numbers) given to |option| (named in errors with the field).
Intrinsics parse_intrinsics_option(const std::string& text, const std::string& option);

// Reads |path| in either form above. Errors name the file, the line and the field.
CameraPair read_intrinsics_file(const std::string& path);

}  // namespace oanet
