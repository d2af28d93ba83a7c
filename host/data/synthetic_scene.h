// The two-view geometry of a synthetic pair (host/data/synthetic_pairs.h): two cameras with photo
// sizes and fields of view from telephoto to wide angle, a scene of planes (facades, ground) and
// clutter in front of both, and the second camera moved and turned as photographers do, so that
// rotations, baselines against depth, forward motion and depth spread resemble those of real
// pairs (docs/data.md, "Synthetic against real"). Camera 1 is the world frame: X2 = R X1 + t.
#pragma once
#include <Eigen/Dense>
#include <random>
#include <vector>

namespace oanet {

struct SynthCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double width = 0, height = 0;
  Eigen::Vector2d project(const Eigen::Vector3d& X) const {
    return {fx * X.x() / X.z() + cx, fy * X.y() / X.z() + cy};
  }
  Eigen::Vector3d ray(const Eigen::Vector2d& p) const {
    return {(p.x() - cx) / fx, (p.y() - cy) / fy, 1.0};
  }
  bool inside(const Eigen::Vector2d& p) const {
    return p.x() >= 0 && p.y() >= 0 && p.x() <= width - 1 && p.y() <= height - 1;
  }
  Eigen::Vector2d random_pixel(std::mt19937_64& rng) const;
};

struct ScenePlane {  // n·X = d in camera-1 coordinates, n pointing away from camera 1
  Eigen::Vector3d n;
  double d = 0;
  Eigen::Vector3d repeat;  // in-plane offset between repeated elements (windows, arches, tiles)
};

struct SynthRig {
  SynthCamera cam1, cam2;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double depth = 0;  // typical scene depth (units of the scene)
  std::vector<ScenePlane> planes;

  // The scene point seen at pixel |p1| of camera 1: on a plane when the ray meets one at a
  // plausible depth, else clutter at a log-normal depth around the scene depth.
  Eigen::Vector3d scene_point(std::mt19937_64& rng, const Eigen::Vector2d& p1) const;
  // Projects X into camera 2; false if behind it or outside the image.
  bool project2(const Eigen::Vector3d& X, Eigen::Vector2d& p2) const;
};

// A rig in which at least a fifth of camera 1's pixels see scene points that camera 2 sees.
SynthRig random_rig(std::mt19937_64& rng);

}  // namespace oanet
