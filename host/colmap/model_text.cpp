// COLMAP's text model (colmap model_converter --output_type TXT; docs/colmap.md):
//   cameras.txt   CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
//   images.txt    IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, then on the next line (always
//                 present, empty for an image without points) POINTS2D[] as (X Y POINT3D_ID)
//   points3D.txt  POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID POINT2D_IDX)
// '#' lines are comments. The "# Number of …" comments are not trusted: nothing is allocated
// from them.
#include <charconv>
#include <filesystem>
#include <limits>
#include <sstream>

#include "host/colmap/model_records.h"
#include "host/core/error.h"
#include "host/data/pairs_file.h"

namespace oanet::colmap_files {
namespace {

constexpr std::int64_t kMaxId = std::numeric_limits<std::uint32_t>::max();
constexpr std::int64_t kMaxIndex = std::numeric_limits<std::int64_t>::max();

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> tokens;
  for (std::string s; in >> s;) tokens.push_back(s);
  return tokens;
}

std::int64_t integer(const std::string& token, const std::string& where, const std::string& field,
                     std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, v);
  OANET_CHECK(ec == std::errc() && ptr == end && v >= lo && v <= hi, where, ": field ", field, " '",
              token, "' is not an integer in [", lo, ", ", hi, "]");
  return v;
}

double number(const std::string& token, const std::string& where, const std::string& field) {
  return parse_finite_number(token, where, field);
}

// Calls |record|(tokens, where) for every line that is neither blank nor a comment; |record|
// may take the next line itself through |next| (images.txt's POINTS2D line).
template <class F>
void for_each_record(const std::string& path, F&& record) {
  std::istringstream in(read_whole_file(path));
  std::string line;
  int number = 0;
  auto next = [&](std::string& out) {
    if (!std::getline(in, out)) return false;
    ++number;
    return true;
  };
  while (next(line)) {
    const std::vector<std::string> tokens = split(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    record(tokens, path + ", line " + std::to_string(number), next);
  }
}

void read_cameras(const std::string& path, ParsedModel& parsed) {
  for_each_record(path, [&](const std::vector<std::string>& tok, const std::string& where, auto&) {
    OANET_CHECK(tok.size() >= 4, where, ": ", tok.size(),
                " fields, expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    const auto id = static_cast<std::uint32_t>(integer(tok[0], where, "CAMERA_ID", 0, kMaxId));
    Camera c;
    c.model = known_model(tok[1], where);
    const std::size_t need = 4 + static_cast<std::size_t>(camera_param_count(c.model));
    OANET_CHECK(tok.size() == need, where, ": field PARAMS: camera ", id, " has ", tok.size() - 4,
                " parameters, ", tok[1], " has ", need - 4, " (", camera_param_names(c.model), ")");
    c.width = integer(tok[2], where, "WIDTH", 1, kMaxIndex);
    c.height = integer(tok[3], where, "HEIGHT", 1, kMaxIndex);
    for (std::size_t i = 4; i < tok.size(); ++i)
      c.params.push_back(number(tok[i], where, "PARAMS[" + std::to_string(i - 4) + "]"));
    add_camera(parsed, id, std::move(c), where);
  });
}

void read_images(const std::string& path, ParsedModel& parsed) {
  for_each_record(path, [&](const std::vector<std::string>& tok, const std::string& where,
                            auto& next) {
    OANET_CHECK(tok.size() == 10, where, ": ", tok.size(),
                " fields, expected 10: IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME (a name "
                "with spaces cannot be stored in COLMAP's text format)");
    ColmapImage image;
    image.id = static_cast<std::uint32_t>(integer(tok[0], where, "IMAGE_ID", 0, kMaxId));
    const std::array<double, 4> q = {number(tok[1], where, "QW"), number(tok[2], where, "QX"),
                                     number(tok[3], where, "QY"), number(tok[4], where, "QZ")};
    const std::array<double, 3> t = {number(tok[5], where, "TX"), number(tok[6], where, "TY"),
                                     number(tok[7], where, "TZ")};
    image.camera_id = static_cast<std::uint32_t>(integer(tok[8], where, "CAMERA_ID", 0, kMaxId));
    image.name = tok[9];
    std::string line;
    OANET_CHECK(next(line), where, ": image ", image.id,
                " has no POINTS2D line after it (the file ends early: truncated?)");
    const std::string points_where =
        where + " (POINTS2D of image " + std::to_string(image.id) + ")";
    const std::vector<std::string> p = split(line);
    OANET_CHECK(p.size() % 3 == 0, points_where, ": ", p.size(),
                " fields, expected a multiple of 3 (X Y POINT3D_ID)");
    for (std::size_t i = 0; i < p.size(); i += 3) {
      const std::string k = std::to_string(i / 3);
      image.points2D.emplace_back(
          colmap_to_project_pixel(number(p[i], points_where, "X of point " + k)),
          colmap_to_project_pixel(number(p[i + 1], points_where, "Y of point " + k)));
      image.point3D_ids.push_back(
          integer(p[i + 2], points_where, "POINT3D_ID of point " + k, kNoPoint3D, kMaxIndex));
    }
    add_image(parsed, std::move(image), q, t, where);
  });
}

void read_points(const std::string& path, ParsedModel& parsed) {
  for_each_record(path, [&](const std::vector<std::string>& tok, const std::string& where, auto&) {
    OANET_CHECK(tok.size() >= 8 && tok.size() % 2 == 0, where, ": ", tok.size(),
                " fields, expected POINT3D_ID X Y Z R G B ERROR and (IMAGE_ID POINT2D_IDX) pairs");
    const auto id = static_cast<std::uint64_t>(integer(tok[0], where, "POINT3D_ID", 0, kMaxIndex));
    Point3D point;
    point.xyz = {number(tok[1], where, "X"), number(tok[2], where, "Y"),
                 number(tok[3], where, "Z")};
    for (int c = 4; c < 7; ++c) integer(tok[c], where, "RGB", 0, 255);
    point.error = number(tok[7], where, "ERROR");
    for (std::size_t i = 8; i < tok.size(); i += 2) {
      const std::string k = std::to_string((i - 8) / 2);
      point.track.push_back(
          {static_cast<std::uint32_t>(integer(tok[i], where, "IMAGE_ID of track " + k, 0, kMaxId)),
           static_cast<std::uint32_t>(
               integer(tok[i + 1], where, "POINT2D_IDX of track " + k, 0, kMaxId))});
    }
    add_point(parsed, id, std::move(point), where);
  });
}

}  // namespace

ParsedModel read_text_model(const std::string& folder) {
  const std::filesystem::path dir(folder);
  ParsedModel parsed;
  read_cameras((dir / kTextFiles[0]).string(), parsed);
  read_images((dir / kTextFiles[1]).string(), parsed);
  read_points((dir / kTextFiles[2]).string(), parsed);
  return parsed;
}

}  // namespace oanet::colmap_files
