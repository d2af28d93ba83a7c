#include "host/colmap/model_records.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <sstream>

#include "host/core/error.h"

namespace oanet::colmap_files {

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  OANET_CHECK(in.good(), "cannot read '", path, "': check the path and its permissions");
  std::stringstream text;
  text << in.rdbuf();
  OANET_CHECK(!in.bad(), "cannot read '", path, "': a read error");
  return text.str();
}

CameraModel known_model(const std::string& name, const std::string& where) {
  const std::optional<CameraModel> m = camera_model_from_name(name);
  OANET_CHECK(m.has_value(), where, ": field MODEL: camera model '", name,
              "' is not supported; supported are ", supported_camera_models(),
              " (re-run the feature extractor with --ImageReader.camera_model set to one)");
  return *m;
}

CameraModel known_model(std::int64_t id, const std::string& where) {
  const std::optional<CameraModel> m = camera_model_from_id(id);
  OANET_CHECK(m.has_value(), where, ": field model_id: camera model id ", id,
              " is not supported; supported are ", supported_camera_models(),
              " (re-run the feature extractor with --ImageReader.camera_model set to one)");
  return *m;
}

void add_camera(ParsedModel& parsed, std::uint32_t id, Camera camera, const std::string& where) {
  const std::string why = why_not_a_camera(camera);
  OANET_CHECK(why.empty(), where, ": camera ", id, " ", why);
  OANET_CHECK(parsed.model.cameras.emplace(id, std::move(camera)).second, where,
              ": field CAMERA_ID: camera ", id, " is listed twice");
}

void add_image(ParsedModel& parsed, ColmapImage image, const std::array<double, 4>& q,
               const std::array<double, 3>& t, const std::string& where) {
  const std::uint32_t id = image.id;
  OANET_CHECK(!image.name.empty(), where, ": field NAME: image ", id, " has an empty name");
  OANET_CHECK(parsed.model.cameras.count(image.camera_id) == 1, where, ": field CAMERA_ID: image ",
              id, " (", image.name, ") references camera ", image.camera_id,
              ", which the model's cameras file does not list");
  const Eigen::Vector4d qv(q[0], q[1], q[2], q[3]);
  OANET_CHECK(qv.allFinite() && qv.norm() > 1e-12, where, ": field QW..QZ: image ", id, " (",
              image.name, ") has the quaternion (", q[0], ", ", q[1], ", ", q[2], ", ", q[3],
              "), not a rotation");
  image.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  image.t = Eigen::Vector3d(t[0], t[1], t[2]);
  OANET_CHECK(image.t.allFinite(), where, ": field TX..TZ: image ", id, " (", image.name,
              ") has a translation that is not finite");
  for (std::size_t i = 0; i < image.points2D.size(); ++i)
    OANET_CHECK(image.points2D[i].allFinite(), where, ": field POINTS2D: point ", i, " of image ",
                id, " (", image.name, ") is not finite");
  OANET_CHECK(parsed.model.images.count(id) == 0, where, ": field IMAGE_ID: image ", id,
              " is listed twice");
  const auto [named, fresh] = parsed.image_by_name.emplace(image.name, id);
  OANET_CHECK(fresh, where, ": field NAME: images ", named->second, " and ", id, " are both '",
              image.name, "'");
  parsed.image_where.emplace(id, where);
  parsed.model.images.emplace(id, std::move(image));
}

void add_point(ParsedModel& parsed, std::uint64_t id, Point3D point, const std::string& where) {
  OANET_CHECK(point.xyz.allFinite(), where, ": field X, Y, Z: point3D ", id, " is not finite");
  OANET_CHECK(std::isfinite(point.error), where, ": field ERROR: point3D ", id, " has the error ",
              point.error);
  parsed.point_where.emplace(id, where);
  OANET_CHECK(parsed.model.points.emplace(id, std::move(point)).second, where,
              ": field POINT3D_ID: point3D ", id, " is listed twice");
}

}  // namespace oanet::colmap_files
