#include "host/data/synthetic_pairs.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "base/error.h"
#include "host/core/memory_limit.h"
#include "host/data/dump_file.h"
#include "host/data/pose_labels.h"
#include "host/data/seeded_random.h"

namespace oanet {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double width = 0, height = 0;
  Vector2d project(const Vector3d& X) const {
    return {fx * X.x() / X.z() + cx, fy * X.y() / X.z() + cy};
  }
  Vector3d ray(const Vector2d& p) const { return {(p.x() - cx) / fx, (p.y() - cy) / fy, 1.0}; }
  bool inside(const Vector2d& p) const {
    return p.x() >= 0 && p.y() >= 0 && p.x() <= width - 1 && p.y() <= height - 1;
  }
  Vector2d random_pixel(std::mt19937_64& rng) const {
    return {uniform(rng, 0, width - 1), uniform(rng, 0, height - 1)};
  }
};

struct Plane {  // n·X = d in camera-1 coordinates, n pointing away from camera 1
  Vector3d n;
  double d = 0;
  Vector3d repeat;  // in-plane offset between repeated elements (windows, arches, tiles)
};

// Camera 1 is the world frame: X2 = R X1 + t.
struct Rig {
  Camera cam1, cam2;
  Eigen::Matrix3d R;
  Vector3d t;
  double depth = 0;  // typical scene depth (units of t)
  std::vector<Plane> planes;
};

struct Correspondence {
  Vector2d p1, p2;  // pixels
  float ratio = 1, mutual = 0;
};

double clamped_normal(std::mt19937_64& rng, double mean, double sigma, double lo, double hi) {
  return std::clamp(mean + sigma * standard_normal(rng), lo, hi);
}

bool bernoulli(std::mt19937_64& rng, double p) { return uniform01(rng) < p; }

Vector3d random_unit(std::mt19937_64& rng) {
  Vector3d v(standard_normal(rng), standard_normal(rng), standard_normal(rng));
  return v.normalized();
}

// Common photo sizes (landscape and portrait) and focal lengths of 35°–65° horizontal fields of
// view, principal point within ~1% of the centre.
Camera random_camera(std::mt19937_64& rng) {
  static constexpr std::array<std::array<double, 2>, 7> kSizes = {
      {{640, 480}, {800, 600}, {1024, 768}, {768, 1024}, {1280, 960}, {1600, 1200}, {1920, 1080}}};
  const auto& size = kSizes[static_cast<std::size_t>(uniform_index(rng, kSizes.size()))];
  Camera c;
  c.width = size[0];
  c.height = size[1];
  const double longest = std::max(c.width, c.height);
  c.fx = longest * uniform(rng, 0.8, 1.6);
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

// Planes facing camera 1 (facades, ground, walls), tilted up to 60° from the optical axis.
std::vector<Plane> random_planes(std::mt19937_64& rng, double depth) {
  std::vector<Plane> planes(static_cast<std::size_t>(1 + uniform_index(rng, 3)));
  for (Plane& p : planes) {
    Vector3d n;
    do {
      n = random_unit(rng);
    } while (n.z() < std::cos(60.0 * std::numbers::pi / 180));
    p.n = n;
    p.d = depth * uniform(rng, 0.7, 1.5) * n.z();
    const Vector3d in_plane = n.cross(random_unit(rng)).normalized();
    p.repeat = in_plane * depth * uniform(rng, 0.03, 0.15);
  }
  return planes;
}

Rig random_rig(std::mt19937_64& rng) {
  Rig rig;
  rig.cam1 = random_camera(rng);
  rig.cam2 = random_camera(rng);
  rig.depth = std::exp(uniform(rng, std::log(3.0), std::log(60.0)));
  // Mostly sideways motion with some forward/backward and vertical component.
  const Vector3d direction =
      Vector3d(uniform(rng, -1, 1), uniform(rng, -0.3, 0.3), uniform(rng, -0.5, 0.5)).normalized();
  const Vector3d centre2 = direction * rig.depth * uniform(rng, 0.05, 0.5);
  const Vector3d target = Vector3d(0, 0, rig.depth) + random_unit(rng) * 0.15 * rig.depth;
  const double roll = (5.0 * std::numbers::pi / 180) * standard_normal(rng);
  rig.R = look_at(centre2, target, roll);
  rig.t = -rig.R * centre2;
  rig.planes = random_planes(rng, rig.depth);
  return rig;
}

// A scene point seen at pixel |p1| of camera 1: on a plane when the ray meets one at a plausible
// depth, else clutter at a log-normal depth around the scene depth.
Vector3d scene_point(std::mt19937_64& rng, const Rig& rig, const Vector2d& p1) {
  const Vector3d ray = rig.cam1.ray(p1);
  if (bernoulli(rng, 0.6)) {
    const Plane& plane =
        rig.planes[static_cast<std::size_t>(uniform_index(rng, rig.planes.size()))];
    const double z = plane.d / plane.n.dot(ray);
    if (z > 0.3 * rig.depth && z < 4 * rig.depth) return ray * z;
  }
  return ray * rig.depth * std::exp(0.35 * standard_normal(rng));
}

// Projects X into camera 2; false if behind it or outside the image.
bool project2(const Rig& rig, const Vector3d& X, Vector2d& p2) {
  const Vector3d X2 = rig.R * X + rig.t;
  if (X2.z() <= 0.05 * rig.depth) return false;
  p2 = rig.cam2.project(X2);
  return rig.cam2.inside(p2);
}

Vector2d noisy(std::mt19937_64& rng, const Vector2d& p, double sigma) {
  return p + sigma * Vector2d(standard_normal(rng), standard_normal(rng));
}

// True matches: confident ratio, usually mutual.
void add_inlier(std::mt19937_64& rng, const Rig& rig, double sigma, Correspondence& c) {
  for (;;) {
    const Vector2d p1 = rig.cam1.random_pixel(rng);
    Vector2d p2;
    if (!project2(rig, scene_point(rng, rig, p1), p2)) continue;
    c.p1 = noisy(rng, p1, sigma);
    c.p2 = noisy(rng, p2, sigma);
    c.ratio = static_cast<float>(clamped_normal(rng, 0.55, 0.18, 0.05, 0.999));
    c.mutual = bernoulli(rng, 0.85) ? 1.0f : 0.0f;
    return;
  }
}

// A mismatch anywhere: ambiguous ratio, rarely mutual.
void add_uniform_outlier(std::mt19937_64& rng, const Rig& rig, Correspondence& c) {
  c.p1 = rig.cam1.random_pixel(rng);
  c.p2 = rig.cam2.random_pixel(rng);
  c.ratio = static_cast<float>(clamped_normal(rng, 0.92, 0.05, 0.5, 1.0));
  c.mutual = bernoulli(rng, 0.2) ? 1.0f : 0.0f;
}

// A patch of image 1 matched to the wrong place in image 2 by a similarity transform: the
// neighbours agree with each other, not with the epipolar geometry. Fairly distinctive.
struct WrongPatch {
  Vector2d c1, c2;
  double radius = 0, scale = 1, angle = 0;
};

WrongPatch random_patch(std::mt19937_64& rng, const Rig& rig) {
  WrongPatch w;
  w.c1 = rig.cam1.random_pixel(rng);
  w.c2 = rig.cam2.random_pixel(rng);
  w.radius = uniform(rng, 0.02, 0.08) * std::max(rig.cam1.width, rig.cam1.height);
  w.scale = uniform(rng, 0.7, 1.4);
  w.angle = uniform(rng, -0.5, 0.5);
  return w;
}

void add_patch_outlier(std::mt19937_64& rng, const Rig& rig, const WrongPatch& w, double sigma,
                       Correspondence& c) {
  // Patches near the border: redraw until both ends are inside the images (a few tries).
  for (int attempt = 0; attempt < 20; ++attempt) {
    const double r = w.radius * std::sqrt(uniform01(rng));
    const double a = uniform(rng, 0, 2 * std::numbers::pi);
    const Vector2d offset(r * std::cos(a), r * std::sin(a));
    c.p1 = w.c1 + offset;
    c.p2 = noisy(rng, w.c2 + w.scale * (Eigen::Rotation2Dd(w.angle) * offset), sigma);
    if (rig.cam1.inside(c.p1) && rig.cam2.inside(c.p2)) break;
  }
  c.ratio = static_cast<float>(clamped_normal(rng, 0.8, 0.1, 0.2, 1.0));
  c.mutual = bernoulli(rng, 0.55) ? 1.0f : 0.0f;
}

// A point on a plane matched to a repetition of itself (k in-plane steps away): near-tied
// descriptors, so the ratio is close to 1.
void add_repeated_outlier(std::mt19937_64& rng, const Rig& rig, double sigma, Correspondence& c) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const Plane& plane =
        rig.planes[static_cast<std::size_t>(uniform_index(rng, rig.planes.size()))];
    const Vector2d p1 = rig.cam1.random_pixel(rng);
    const Vector3d ray = rig.cam1.ray(p1);
    const double z = plane.d / plane.n.dot(ray);
    if (!(z > 0)) continue;
    static constexpr std::array<double, 4> kSteps = {-2, -1, 1, 2};
    const double k = kSteps[static_cast<std::size_t>(uniform_index(rng, kSteps.size()))];
    Vector2d p2;
    if (!project2(rig, ray * z + k * plane.repeat, p2)) continue;
    c.p1 = noisy(rng, p1, sigma);
    c.p2 = noisy(rng, p2, sigma);
    c.ratio = static_cast<float>(clamped_normal(rng, 0.95, 0.04, 0.6, 1.0));
    c.mutual = bernoulli(rng, 0.35) ? 1.0f : 0.0f;
    return;
  }
  add_uniform_outlier(rng, rig, c);
}

std::vector<Correspondence> outliers(std::mt19937_64& rng, const Rig& rig, double sigma,
                                     std::int64_t count) {
  // Per-pair mixture of the three kinds.
  const double wu = uniform(rng, 0.2, 1), wp = uniform(rng, 0.2, 1), wr = uniform(rng, 0.2, 1);
  std::vector<WrongPatch> patches(static_cast<std::size_t>(1 + uniform_index(rng, 6)));
  for (WrongPatch& w : patches) w = random_patch(rng, rig);
  std::vector<Correspondence> out(static_cast<std::size_t>(count));
  for (Correspondence& c : out) {
    const double u = uniform(rng, 0, wu + wp + wr);
    if (u < wu) {
      add_uniform_outlier(rng, rig, c);
    } else if (u < wu + wp) {
      add_patch_outlier(rng, rig,
                        patches[static_cast<std::size_t>(uniform_index(rng, patches.size()))],
                        sigma, c);
    } else {
      add_repeated_outlier(rng, rig, sigma, c);
    }
  }
  return out;
}

std::uint64_t pair_seed(std::uint64_t seed, std::int64_t index) {
  std::uint64_t x = seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(index) + 1;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

PairRecord to_record(const Rig& rig, const std::vector<Correspondence>& matches) {
  PairRecord r;
  r.points = static_cast<std::int64_t>(matches.size());
  for (const Correspondence& c : matches) {
    const Vector3d x1 = rig.cam1.ray(c.p1), x2 = rig.cam2.ray(c.p2);
    r.xs.insert(r.xs.end(), {static_cast<float>(x1.x()), static_cast<float>(x1.y()),
                             static_cast<float>(x2.x()), static_cast<float>(x2.y())});
    r.ratios.push_back(c.ratio);
    r.mutuals.push_back(c.mutual);
  }
  std::array<double, 9> R{};
  std::array<double, 3> t{};
  const Vector3d unit_t = rig.t.normalized();
  for (int i = 0; i < 9; ++i) R[i] = rig.R(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) t[i] = unit_t[i];
  for (int i = 0; i < 9; ++i) r.R[i] = static_cast<float>(R[i]);
  for (int i = 0; i < 3; ++i) r.t[i] = static_cast<float>(t[i]);
  r.ys.resize(matches.size());
  episym_labels(r.xs.data(), r.points, unit_essential(R, t), r.ys.data());
  r.cx1 = static_cast<float>(rig.cam1.cx);
  r.cy1 = static_cast<float>(rig.cam1.cy);
  r.cx2 = static_cast<float>(rig.cam2.cx);
  r.cy2 = static_cast<float>(rig.cam2.cy);
  r.f1 = {static_cast<float>(rig.cam1.fx), static_cast<float>(rig.cam1.fy)};
  r.f2 = {static_cast<float>(rig.cam2.fx), static_cast<float>(rig.cam2.fy)};
  return r;
}

}  // namespace

void SynthOptions::validate() const {
  OANET_CHECK(pairs >= 1, "--pairs must be at least 1, got ", pairs);
  OANET_CHECK(points >= kMinCorrespondences, "--points must be at least ", kMinCorrespondences,
              ", got ", points);
  OANET_CHECK(min_points >= kMinCorrespondences && min_points <= points,
              "--min-points must be in [", kMinCorrespondences, ", --points = ", points, "], got ",
              min_points);
  OANET_CHECK(outlier_min >= 0 && outlier_min <= outlier_max && outlier_max < 1,
              "the outlier range must satisfy 0 <= --outlier-min <= --outlier-max < 1, got [",
              outlier_min, ", ", outlier_max, "]");
}

PairRecord synthesize_pair(const SynthOptions& options, std::int64_t index) {
  std::mt19937_64 rng(pair_seed(options.seed, index));
  const Rig rig = random_rig(rng);
  const std::int64_t n =
      options.min_points + uniform_index(rng, options.points - options.min_points + 1);
  const double outlier_fraction = uniform(rng, options.outlier_min, options.outlier_max);
  // Keep at least 8 true matches so every pair has a defined pose.
  const std::int64_t n_out = std::min<std::int64_t>(
      n - kMinCorrespondences, std::llround(outlier_fraction * static_cast<double>(n)));
  const double sigma = uniform(rng, 0.3, 1.5);  // keypoint noise, pixels
  std::vector<Correspondence> matches(static_cast<std::size_t>(n - n_out));
  for (Correspondence& c : matches) add_inlier(rng, rig, sigma, c);
  const std::vector<Correspondence> wrong = outliers(rng, rig, sigma, n_out);
  matches.insert(matches.end(), wrong.begin(), wrong.end());
  // Real dumps list matches in keypoint order, not inliers first.
  for (std::int64_t i = n - 1; i > 0; --i)
    std::swap(matches[static_cast<std::size_t>(i)],
              matches[static_cast<std::size_t>(uniform_index(rng, i + 1))]);
  return to_record(rig, matches);
}

namespace {

// "56.0 TB": a byte count for messages.
std::string bytes_text(double bytes) {
  const char* units[] = {"B", "KB", "MB", "GB", "TB", "PB", "EB"};
  int unit = 0;
  for (; bytes >= 1000 && unit < 6; ++unit) bytes /= 1000;
  return detail::concat(std::round(bytes * 10) / 10, " ", units[unit]);
}

void check_fits(const SynthOptions& o, const std::string& path) {
  const double bytes = dump_file_bytes(static_cast<double>(o.pairs), static_cast<double>(o.points));
  const std::string size =
      detail::concat("cannot write '", path, "': --pairs ", o.pairs, " of up to --points ",
                     o.points, " make a file of up to ", bytes_text(bytes),
                     " (28 bytes a correspondence, ", bytes_text(kDumpPairOverhead), " a pair)");
  const double memory = static_cast<double>(physical_memory_bytes());
  OANET_CHECK(2 * bytes <= memory, size, "; it is built in memory, twice that while written, and ",
              "this machine has ", bytes_text(memory), ": give fewer --pairs or --points");
  std::error_code error;
  const std::filesystem::path folder = std::filesystem::absolute(path, error).parent_path();
  const std::filesystem::space_info space = std::filesystem::space(folder, error);
  OANET_CHECK(error || bytes <= static_cast<double>(space.available), size, "; '", folder.string(),
              "' has ", bytes_text(static_cast<double>(space.available)), " free (",
              std::strerror(ENOSPC), "): give fewer --pairs or --points, or write elsewhere");
}

}  // namespace

void write_synthetic_dataset(const SynthOptions& options, const std::string& path,
                             const std::function<void(std::int64_t, std::int64_t)>& progress) {
  options.validate();
  check_fits(options, path);
  DumpWriter writer(path);
  for (std::int64_t i = 0; i < options.pairs; ++i) {
    writer.append(synthesize_pair(options, i));
    if (progress) progress(i + 1, options.pairs);
  }
  writer.commit();
}

}  // namespace oanet
