#include "host/data/synthetic_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "base/error.h"
#include "host/data/seeded_random.h"

namespace oanet {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kDegree = std::numbers::pi / 180;

double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::exp(uniform(rng, std::log(lo), std::log(hi)));
}

Vector3d random_unit(std::mt19937_64& rng) {
  return Vector3d(standard_normal(rng), standard_normal(rng), standard_normal(rng)).normalized();
}

// Common photo sizes (landscape and portrait); the focal length log-uniform in 0.6–3 times the
// longer side: fields of view of 80° (a phone's wide angle) down to 19° (the turntable and
// telephoto scenes: Middlebury, the rig of ../shared/data/photos); principal point within ~1%
// of the centre.
SynthCamera random_camera(std::mt19937_64& rng) {
  static constexpr std::array<std::array<double, 2>, 8> kSizes = {{{640, 480},
                                                                   {800, 600},
                                                                   {1024, 768},
                                                                   {768, 1024},
                                                                   {1280, 960},
                                                                   {1536, 1024},
                                                                   {1600, 1200},
                                                                   {1920, 1080}}};
  const auto& size = kSizes[static_cast<std::size_t>(uniform_index(rng, kSizes.size()))];
  SynthCamera c;
  c.width = size[0];
  c.height = size[1];
  c.fx = std::max(c.width, c.height) * log_uniform(rng, 0.6, 3.0);
  c.fy = c.fx * (1.0 + 0.002 * standard_normal(rng));
  c.cx = (c.width - 1) / 2 + 0.01 * c.width * standard_normal(rng);
  c.cy = (c.height - 1) / 2 + 0.01 * c.height * standard_normal(rng);
  return c;
}

// World→camera rotation of a camera at |centre| looking at |target| (OpenCV frame: x right,
// y down, z forward), rolled by |roll| radians.
Eigen::Matrix3d look_at(const Vector3d& centre, const Vector3d& target, double roll) {
  const Vector3d z = (target - centre).normalized();
  const Vector3d x = Vector3d::UnitY().cross(z).normalized();
  const Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  return Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix() * R;
}

// Planes facing camera 1 (facades, ground, walls), tilted up to 50° from the optical axis, at
// 0.8–1.25 times the scene depth: the true matches of real pairs spread their depths by 1.45×
// (p90 / p10, median over pairs).
std::vector<ScenePlane> random_planes(std::mt19937_64& rng, double depth) {
  std::vector<ScenePlane> planes(static_cast<std::size_t>(1 + uniform_index(rng, 3)));
  for (ScenePlane& p : planes) {
    Vector3d n;
    do {
      n = random_unit(rng);
    } while (n.z() < std::cos(50 * kDegree));
    p.n = n;
    p.d = depth * uniform(rng, 0.8, 1.25) * n.z();
    const Vector3d in_plane = n.cross(random_unit(rng)).normalized();
    p.repeat = in_plane * depth * uniform(rng, 0.03, 0.15);
  }
  return planes;
}

SynthRig random_geometry(std::mt19937_64& rng) {
  SynthRig rig;
  rig.cam1 = random_camera(rng);
  // Most pairs of a collection come from one camera; a third (internet photos) do not.
  rig.cam2 = uniform01(rng) < 0.67 ? rig.cam1 : random_camera(rng);
  rig.depth = log_uniform(rng, 3, 60);
  // Mostly sideways motion with some forward/backward and vertical component, of 8–90% of the
  // depth; camera 2 looks at the scene centre moved by up to 45% of the depth, so that it turns
  // more than the baseline alone would make it (real pairs: 30° median, up to 55°).
  const Vector3d direction =
      Vector3d(uniform(rng, -1, 1), uniform(rng, -0.3, 0.3), uniform(rng, -0.6, 0.6)).normalized();
  const Vector3d centre2 = direction * rig.depth * log_uniform(rng, 0.1, 1.2);
  const Vector3d aside = Vector3d(uniform(rng, -1, 1), uniform(rng, -0.3, 0.3), 0).normalized();
  const Vector3d target = Vector3d(0, 0, rig.depth) + aside * uniform(rng, 0, 1.4) * rig.depth;
  // A few degrees of roll; one pair in ten turned by up to 30° (a tilted hand-held shot).
  const double roll =
      uniform01(rng) < 0.1 ? uniform(rng, -30, 30) * kDegree : 4 * kDegree * standard_normal(rng);
  rig.R = look_at(centre2, target, roll);
  rig.t = -rig.R * centre2;
  rig.planes = random_planes(rng, rig.depth);
  return rig;
}

// The share of 100 pixels of camera 1 whose scene point camera 2 sees.
double overlap(std::mt19937_64& rng, const SynthRig& rig) {
  int seen = 0;
  Vector2d p2;
  for (int i = 0; i < 100; ++i)
    seen += rig.project2(rig.scene_point(rng, rig.cam1.random_pixel(rng)), p2);
  return seen / 100.0;
}

}  // namespace

Vector2d SynthCamera::random_pixel(std::mt19937_64& rng) const {
  return {uniform(rng, 0, width - 1), uniform(rng, 0, height - 1)};
}

Vector3d SynthRig::scene_point(std::mt19937_64& rng, const Vector2d& p1) const {
  const Vector3d ray = cam1.ray(p1);
  if (uniform01(rng) < 0.6) {
    const ScenePlane& plane = planes[static_cast<std::size_t>(uniform_index(rng, planes.size()))];
    const double z = plane.d / plane.n.dot(ray);
    if (z > 0.3 * depth && z < 4 * depth) return ray * z;
  }
  return ray * depth * std::exp(0.2 * standard_normal(rng));
}

bool SynthRig::project2(const Vector3d& X, Vector2d& p2) const {
  const Vector3d X2 = R * X + t;
  if (X2.z() <= 0.05 * depth) return false;
  p2 = cam2.project(X2);
  return cam2.inside(p2);
}

SynthRig random_rig(std::mt19937_64& rng) {
  // Wide turns of narrow cameras often leave no overlap: draw again. Half the draws pass.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    SynthRig rig = random_geometry(rng);
    if (overlap(rng, rig) >= 0.2) return rig;
  }
  throw Error("synthetic pairs: no rig with overlapping views in 1000 draws (a bug)");
}

}  // namespace oanet
