#include "host/colmap/camera_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/error.h"
#include "host/match/intrinsics.h"

namespace oanet {
namespace {

struct ModelInfo {
  CameraModel model;
  const char* name;
  int params;
  const char* param_names;
};

constexpr std::array<ModelInfo, 5> kModels = {{
    {CameraModel::kSimplePinhole, "SIMPLE_PINHOLE", 3, "f, cx, cy"},
    {CameraModel::kPinhole, "PINHOLE", 4, "fx, fy, cx, cy"},
    {CameraModel::kSimpleRadial, "SIMPLE_RADIAL", 4, "f, cx, cy, k"},
    {CameraModel::kRadial, "RADIAL", 5, "f, cx, cy, k1, k2"},
    {CameraModel::kOpenCV, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2"},
}};

const ModelInfo& info(CameraModel model) { return kModels[static_cast<std::size_t>(model)]; }

// The pinhole part, in COLMAP's pixels, and the distortion of any of the five models.
struct Pinhole {
  double fx, fy, cx, cy;
};
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
};

// Parameters are indexed only after why_not_a_camera has checked their count.
void check_camera(const Camera& camera) {
  const std::string why = why_not_a_camera(camera);
  OANET_CHECK(why.empty(), "camera ", why);
}

Pinhole pinhole(const Camera& c) {
  check_camera(c);
  const std::vector<double>& p = c.params;
  switch (c.model) {
    case CameraModel::kSimplePinhole:
    case CameraModel::kSimpleRadial:
    case CameraModel::kRadial:
      return {p[0], p[0], p[1], p[2]};
    case CameraModel::kPinhole:
    case CameraModel::kOpenCV:
      return {p[0], p[1], p[2], p[3]};
  }
  return {};
}

Distortion distortion(const Camera& c) {
  check_camera(c);
  const std::vector<double>& p = c.params;
  Distortion d;
  switch (c.model) {
    case CameraModel::kSimplePinhole:
    case CameraModel::kPinhole:
      break;
    case CameraModel::kSimpleRadial:
      d.k1 = p[3];
      break;
    case CameraModel::kRadial:
      d.k1 = p[3];
      d.k2 = p[4];
      break;
    case CameraModel::kOpenCV:
      d = {p[4], p[5], p[6], p[7]};
      break;
  }
  return d;
}

// The displacement the distortion adds to (u, v), and its Jacobian.
Eigen::Vector2d displacement(const Distortion& d, const Eigen::Vector2d& x, Eigen::Matrix2d* J) {
  const double u = x.x(), v = x.y();
  const double r2 = u * u + v * v;
  const double radial = d.k1 * r2 + d.k2 * r2 * r2;
  const Eigen::Vector2d delta(u * radial + 2 * d.p1 * u * v + d.p2 * (r2 + 2 * u * u),
                              v * radial + 2 * d.p2 * u * v + d.p1 * (r2 + 2 * v * v));
  if (J) {
    const double dradial = 2 * (d.k1 + 2 * d.k2 * r2);  // d radial / d(u or v), over u or v
    (*J)(0, 0) = radial + u * dradial * u + 2 * d.p1 * v + 6 * d.p2 * u;
    (*J)(0, 1) = u * dradial * v + 2 * d.p1 * u + 2 * d.p2 * v;
    (*J)(1, 0) = v * dradial * u + 2 * d.p2 * v + 2 * d.p1 * u;
    (*J)(1, 1) = radial + v * dradial * v + 2 * d.p2 * u + 6 * d.p1 * v;
  }
  return delta;
}

std::string describe(const Camera& c) {
  std::ostringstream o;
  o.precision(9);
  o << camera_model_name(c.model) << " (" << camera_param_names(c.model) << " =";
  for (double p : c.params) o << " " << p;
  o << ")";
  return o.str();
}

}  // namespace

const char* camera_model_name(CameraModel model) { return info(model).name; }

std::optional<CameraModel> camera_model_from_name(std::string_view name) {
  for (const ModelInfo& m : kModels)
    if (name == m.name) return m.model;
  return std::nullopt;
}

std::optional<CameraModel> camera_model_from_id(std::int64_t id) {
  for (const ModelInfo& m : kModels)
    if (id == static_cast<int>(m.model)) return m.model;
  return std::nullopt;
}

std::string supported_camera_models() {
  std::string s;
  for (const ModelInfo& m : kModels)
    s += (s.empty() ? "" : ", ") + std::string(m.name) + " (" +
         std::to_string(static_cast<int>(m.model)) + ")";
  return s;
}

int camera_param_count(CameraModel model) { return info(model).params; }

const char* camera_param_names(CameraModel model) { return info(model).param_names; }

std::string why_not_a_camera(const Camera& c) {
  const int need = camera_param_count(c.model);
  if (static_cast<int>(c.params.size()) != need)
    return detail::concat("has ", c.params.size(), " parameters, ", camera_model_name(c.model),
                          " needs ", need, " (", camera_param_names(c.model), ")");
  for (std::size_t i = 0; i < c.params.size(); ++i)
    if (!std::isfinite(c.params[i]))
      return detail::concat("parameter ", i, " of ", camera_model_name(c.model), " (",
                            camera_param_names(c.model), ") is ", c.params[i],
                            ", not a finite number");
  const bool two_focals = c.model == CameraModel::kPinhole || c.model == CameraModel::kOpenCV;
  if (!(c.params[0] > 0) || (two_focals && !(c.params[1] > 0)))
    return "has a focal length that is not positive: " + describe(c);
  if (c.width <= 0 || c.height <= 0)
    return detail::concat("has the size ", c.width, "x", c.height,
                          ", not a positive width and height");
  // The bounds oanet match holds any K to (host/match/intrinsics.h).
  const double side = std::max(c.width, c.height);
  for (int i = 0; i < (two_focals ? 2 : 1); ++i)
    if (c.params[static_cast<std::size_t>(i)] > kMaxFocalSides * side)
      return detail::concat("has a focal length over ", kMaxFocalSides,
                            " times its longer side: ", describe(c));
  const std::size_t cx = two_focals ? 2 : 1;
  for (const auto& [value, size] :
       {std::pair{c.params[cx], double(c.width)}, std::pair{c.params[cx + 1], double(c.height)}})
    if (value < -kPrincipalPointSides * size || value > (1 + kPrincipalPointSides) * size)
      return detail::concat("has a principal point more than ", kPrincipalPointSides,
                            " image sizes outside the image: ", describe(c));
  return "";
}

std::array<double, 9> intrinsics_matrix(const Camera& camera) {
  const Pinhole p = pinhole(camera);
  return {p.fx, 0, colmap_to_project_pixel(p.cx), 0, p.fy, colmap_to_project_pixel(p.cy), 0, 0, 1};
}

bool has_distortion(const Camera& camera) {
  const Distortion d = distortion(camera);
  return d.k1 != 0 || d.k2 != 0 || d.p1 != 0 || d.p2 != 0;
}

Eigen::Vector2d distort_normalized(const Camera& camera, const Eigen::Vector2d& undistorted) {
  return undistorted + displacement(distortion(camera), undistorted, nullptr);
}

Eigen::Vector2d undistort_normalized(const Camera& camera, const Eigen::Vector2d& distorted) {
  const Distortion d = distortion(camera);
  // Newton on x + δ(x) = distorted, from the distorted point: near the image centre the
  // distortion is a small perturbation, so this converges in a few steps to the root nearest
  // the centre, the only one where the mapping is orientation-preserving (det J > 0).
  constexpr int kMaxIterations = 100;
  const double tolerance = 1e-12 * (1 + distorted.norm());
  Eigen::Vector2d x = distorted;
  Eigen::Matrix2d J;
  for (int i = 0; i < kMaxIterations && x.allFinite(); ++i) {
    const Eigen::Vector2d residual = x + displacement(d, x, &J) - distorted;
    J += Eigen::Matrix2d::Identity();
    if (residual.norm() <= tolerance && J.determinant() > 0) return x;
    x -= J.partialPivLu().solve(residual);
  }
  std::ostringstream o;
  o.precision(9);
  o << "cannot undistort the normalized point (" << distorted.x() << ", " << distorted.y()
    << ") under the camera " << describe(camera)
    << ": Newton's method found no point whose distortion it is; the distortion parameters "
       "are wrong for this part of the image";
  throw Error(o.str());
}

Eigen::Vector2d undistort_pixel(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Pinhole p = pinhole(camera);
  if (!has_distortion(camera)) return pixel;
  const std::array<double, 9> K = intrinsics_matrix(camera);
  const Eigen::Vector2d distorted((pixel.x() - K[2]) / p.fx, (pixel.y() - K[5]) / p.fy);
  const Eigen::Vector2d x = undistort_normalized(camera, distorted);
  return {p.fx * x.x() + K[2], p.fy * x.y() + K[5]};
}

Eigen::Vector2d distort_pixel(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Pinhole p = pinhole(camera);
  const std::array<double, 9> K = intrinsics_matrix(camera);
  const Eigen::Vector2d x((pixel.x() - K[2]) / p.fx, (pixel.y() - K[5]) / p.fy);
  const Eigen::Vector2d xd = distort_normalized(camera, x);
  return {p.fx * xd.x() + K[2], p.fy * xd.y() + K[5]};
}

}  // namespace oanet
