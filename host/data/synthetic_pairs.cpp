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
#include "host/core/config.h"
#include "host/data/dump_file.h"
#include "host/data/pose_labels.h"
#include "host/data/seeded_random.h"
#include "host/data/synthetic_scene.h"

namespace oanet {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Correspondence {
  Vector2d p1, p2;  // pixels
  float ratio = 1, mutual = 0;
  MatchKind kind = MatchKind::kWrong;
};

bool bernoulli(std::mt19937_64& rng, double p) { return uniform01(rng) < p; }

double exponential(std::mt19937_64& rng, double mean) {
  return -mean * std::log1p(-uniform01(rng));
}

// The laws of the side channels, fitted to the Strecha training dumps (docs/data.md): a true
// match's ratio is U^(1/a) (a = 2.2: median 0.73, 10th percentile 0.35, as measured), and it is
// mutual the more often the more distinctive it is; a wrong match's ratio is 1 − w with w
// exponential (mean 0.087: median 0.94, 10th percentile 0.78), mutual 21% of the time; a wrong
// match near its epipolar line has w of mean 0.14 (median ratio 0.90) and is mutual 37% of the
// time. a and the wrong matches' mean vary per pair (harder and easier pairs).
struct SideChannelLaws {
  double true_exponent = 2.2, wrong_mean = 0.087;

  void true_match(std::mt19937_64& rng, Correspondence& c) const {
    const double r = std::pow(uniform01(rng), 1 / true_exponent);
    c.ratio = static_cast<float>(std::max(r, 0.02));
    c.mutual = bernoulli(rng, 0.97 - 0.45 * r * r) ? 1.0f : 0.0f;
  }
  void wrong_match(std::mt19937_64& rng, double mean, double mutual_base, double mutual_slope,
                   Correspondence& c) const {
    const double w = exponential(rng, mean);
    c.ratio = static_cast<float>(std::clamp(1 - w, 0.05, 1.0));
    c.mutual = bernoulli(rng, mutual_base + mutual_slope * w) ? 1.0f : 0.0f;
  }
  void off_line(std::mt19937_64& rng, Correspondence& c) const {
    wrong_match(rng, wrong_mean, 0.12, 1.0, c);
  }
  void near_line(std::mt19937_64& rng, Correspondence& c) const {
    wrong_match(rng, 1.6 * wrong_mean, 0.2, 1.2, c);
  }
};

SideChannelLaws random_laws(std::mt19937_64& rng) {
  SideChannelLaws laws;
  laws.true_exponent = std::exp(uniform(rng, std::log(1.6), std::log(3.0)));
  laws.wrong_mean = uniform(rng, 0.06, 0.12);
  return laws;
}

// The labelling of the dump (numpy episym under the true pose) for one correspondence.
struct Labeller {
  const SynthRig& rig;
  std::array<double, 9> E;
  float threshold = static_cast<float>(LossConfig{}.obj_geod_th);

  float episym(const Vector2d& p1, const Vector2d& p2) const {
    const Vector3d x1 = rig.cam1.ray(p1), x2 = rig.cam2.ray(p2);
    const std::array<float, 4> xs = {static_cast<float>(x1.x()), static_cast<float>(x1.y()),
                                     static_cast<float>(x2.x()), static_cast<float>(x2.y())};
    float y = 0;
    episym_labels(xs.data(), 1, E, &y);
    return y;
  }
  bool inlier(const Vector2d& p1, const Vector2d& p2) const { return episym(p1, p2) < threshold; }
};

Labeller labeller_of(const SynthRig& rig) {
  std::array<double, 9> R{};
  std::array<double, 3> t{};
  for (int i = 0; i < 9; ++i) R[static_cast<std::size_t>(i)] = rig.R(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) t[static_cast<std::size_t>(i)] = rig.t[i];
  return {rig, unit_essential(R, t)};
}

// The octave of a keypoint (see SynthOptions::noise_min): 0 with probability 3/4, each next one
// a quarter as likely, at most 3.
int keypoint_octave(std::mt19937_64& rng) {
  int octave = 0;
  while (octave < 3 && bernoulli(rng, 0.25)) ++octave;
  return octave;
}

Vector2d noisy(std::mt19937_64& rng, const Vector2d& p, double sigma) {
  return p + sigma * Vector2d(standard_normal(rng), standard_normal(rng));
}

void add_true_match(std::mt19937_64& rng, const SynthRig& rig, double sigma,
                    const SideChannelLaws& laws, Correspondence& c) {
  // random_rig guarantees that a fifth of the pixels see a point both cameras see.
  for (;;) {
    const Vector2d p1 = rig.cam1.random_pixel(rng);
    Vector2d p2;
    if (!rig.project2(rig.scene_point(rng, p1), p2)) continue;
    const double s = sigma * std::ldexp(1.0, keypoint_octave(rng));
    c.p1 = noisy(rng, p1, s);
    c.p2 = noisy(rng, p2, s);
    c.kind = MatchKind::kTrue;
    laws.true_match(rng, c);
    return;
  }
}

// The segment of pixel line A u + B v + C = 0 inside camera |cam|'s image; false if it misses.
bool line_in_image(const SynthCamera& cam, double A, double B, double C, Vector2d& a, Vector2d& b) {
  std::vector<Vector2d> ends;
  const double w = cam.width - 1, h = cam.height - 1;
  if (std::abs(B) > 1e-12)
    for (double u : {0.0, w})
      if (const double v = -(A * u + C) / B; v >= 0 && v <= h) ends.emplace_back(u, v);
  if (std::abs(A) > 1e-12)
    for (double v : {0.0, h})
      if (const double u = -(B * v + C) / A; u >= 0 && u <= w) ends.emplace_back(u, v);
  if (ends.size() < 2) return false;
  a = ends[0];
  b = ends[1];
  return true;
}

// A wrong match near the epipolar line of a pixel of image 1, off the line by a distance whose
// symmetric epipolar distance is uniform in the label band (the real labelled inliers past 3 px
// spread evenly to the band's edge), and along it near the true match (a similar structure a
// little further along: 70%, at an exponential distance of mean 5% of the image) or anywhere
// (repeated structure along the baseline). Real near-line matches triangulate near the true
// depth: their depths spread 4.4× against 1.45× for the true matches (medians over pairs).
bool add_near_line(std::mt19937_64& rng, const Labeller& label, const SideChannelLaws& laws,
                   Correspondence& c) {
  const SynthRig& rig = label.rig;
  const SynthCamera& k = rig.cam2;
  Eigen::Matrix3d E;
  for (int i = 0; i < 9; ++i) E(i / 3, i % 3) = label.E[static_cast<std::size_t>(i)];
  for (int attempt = 0; attempt < 20; ++attempt) {
    const Vector2d p1 = rig.cam1.random_pixel(rng);
    const Vector3d l = E * rig.cam1.ray(p1);  // a x + b y + c = 0, normalized image-2 coords
    // The same line in pixels: A u + B v + C = 0.
    const double A = l.x() / k.fx, B = l.y() / k.fy;
    const double C = l.z() - l.x() * k.cx / k.fx - l.y() * k.cy / k.fy;
    Vector2d foot;
    if (bernoulli(rng, 0.7)) {
      Vector2d p2;
      if (!rig.project2(rig.scene_point(rng, p1), p2)) continue;
      const double along = exponential(rng, 0.05 * std::max(k.width, k.height));
      foot = p2 + (bernoulli(rng, 0.5) ? along : -along) * Vector2d(-B, A).normalized();
    } else {
      Vector2d a, b;
      if (!line_in_image(k, A, B, C, a, b)) continue;
      foot = a + uniform01(rng) * (b - a);
    }
    const Vector3d x2 = k.ray(foot);
    const double n2 = l.head<2>().squaredNorm();
    const double n1 = (E.transpose() * x2).head<2>().squaredNorm();
    // ys = (δ |l|)² (1/n1 + 1/n2) for a step δ along the line's unit normal.
    const double target = uniform01(rng) * std::sqrt(static_cast<double>(label.threshold));
    const double delta =
        (bernoulli(rng, 0.5) ? 1 : -1) * target / std::sqrt(n2 * (1 / n1 + 1 / n2));
    const Vector2d off = x2.head<2>() + delta * l.head<2>() / std::sqrt(n2);
    c.p1 = p1;
    c.p2 = {k.fx * off.x() + k.cx, k.fy * off.y() + k.cy};
    if (!k.inside(c.p2) || !label.inlier(c.p1, c.p2)) continue;
    c.kind = MatchKind::kNearLine;
    laws.near_line(rng, c);
    return true;
  }
  return false;
}

// A mismatch anywhere.
void place_uniform(std::mt19937_64& rng, const SynthRig& rig, Correspondence& c) {
  c.p1 = rig.cam1.random_pixel(rng);
  c.p2 = rig.cam2.random_pixel(rng);
}

// A patch of image 1 matched to the wrong place in image 2 by a similarity transform: the
// neighbours agree with each other, not with the epipolar geometry.
struct WrongPatch {
  Vector2d c1, c2;
  double radius = 0, scale = 1, angle = 0;
};

WrongPatch random_patch(std::mt19937_64& rng, const SynthRig& rig) {
  WrongPatch w;
  w.c1 = rig.cam1.random_pixel(rng);
  w.c2 = rig.cam2.random_pixel(rng);
  w.radius = uniform(rng, 0.02, 0.08) * std::max(rig.cam1.width, rig.cam1.height);
  w.scale = uniform(rng, 0.7, 1.4);
  w.angle = uniform(rng, -0.5, 0.5);
  return w;
}

void place_in_patch(std::mt19937_64& rng, const SynthRig& rig, const WrongPatch& w, double sigma,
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
}

// A point on a plane matched to a repetition of itself (k in-plane steps away).
void place_repeated(std::mt19937_64& rng, const SynthRig& rig, double sigma, Correspondence& c) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const ScenePlane& plane =
        rig.planes[static_cast<std::size_t>(uniform_index(rng, rig.planes.size()))];
    const Vector2d p1 = rig.cam1.random_pixel(rng);
    const Vector3d ray = rig.cam1.ray(p1);
    const double z = plane.d / plane.n.dot(ray);
    if (!(z > 0)) continue;
    static constexpr std::array<double, 4> kSteps = {-2, -1, 1, 2};
    const double k = kSteps[static_cast<std::size_t>(uniform_index(rng, kSteps.size()))];
    Vector2d p2;
    if (!rig.project2(ray * z + k * plane.repeat, p2)) continue;
    c.p1 = noisy(rng, p1, sigma);
    c.p2 = noisy(rng, p2, sigma);
    return;
  }
  place_uniform(rng, rig, c);
}

// Wrong matches off their epipolar lines, a per-pair mixture of the three kinds; one that lands
// in the label band by chance is drawn again (near-line matches are add_near_line's).
std::vector<Correspondence> off_line_matches(std::mt19937_64& rng, const Labeller& label,
                                             double sigma, const SideChannelLaws& laws,
                                             std::int64_t count) {
  const SynthRig& rig = label.rig;
  const double wu = uniform(rng, 0.2, 1), wp = uniform(rng, 0.2, 1), wr = uniform(rng, 0.2, 1);
  std::vector<WrongPatch> patches(static_cast<std::size_t>(1 + uniform_index(rng, 6)));
  for (WrongPatch& w : patches) w = random_patch(rng, rig);
  std::vector<Correspondence> out(static_cast<std::size_t>(count));
  for (Correspondence& c : out) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const double u = uniform(rng, 0, wu + wp + wr);
      if (u < wu) {
        place_uniform(rng, rig, c);
      } else if (u < wu + wp) {
        place_in_patch(rng, rig,
                       patches[static_cast<std::size_t>(uniform_index(rng, patches.size()))], sigma,
                       c);
      } else {
        place_repeated(rng, rig, sigma, c);
      }
      if (!label.inlier(c.p1, c.p2)) break;
    }
    c.kind = MatchKind::kWrong;
    laws.off_line(rng, c);
  }
  return out;
}

std::uint64_t pair_seed(std::uint64_t seed, std::int64_t index) {
  std::uint64_t x = seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(index) + 1;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

SyntheticPair to_pair(const SynthRig& rig, const Labeller& label,
                      const std::vector<Correspondence>& matches) {
  SyntheticPair pair;
  PairRecord& r = pair.record;
  r.points = static_cast<std::int64_t>(matches.size());
  for (const Correspondence& c : matches) {
    const Vector3d x1 = rig.cam1.ray(c.p1), x2 = rig.cam2.ray(c.p2);
    r.xs.insert(r.xs.end(), {static_cast<float>(x1.x()), static_cast<float>(x1.y()),
                             static_cast<float>(x2.x()), static_cast<float>(x2.y())});
    r.ratios.push_back(c.ratio);
    r.mutuals.push_back(c.mutual);
    pair.kinds.push_back(c.kind);
  }
  const Vector3d unit_t = rig.t.normalized();
  for (int i = 0; i < 9; ++i)
    r.R[static_cast<std::size_t>(i)] = static_cast<float>(rig.R(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) r.t[static_cast<std::size_t>(i)] = static_cast<float>(unit_t[i]);
  r.ys.resize(matches.size());
  episym_labels(r.xs.data(), r.points, label.E, r.ys.data());
  r.cx1 = static_cast<float>(rig.cam1.cx);
  r.cy1 = static_cast<float>(rig.cam1.cy);
  r.cx2 = static_cast<float>(rig.cam2.cx);
  r.cy2 = static_cast<float>(rig.cam2.cy);
  r.f1 = {static_cast<float>(rig.cam1.fx), static_cast<float>(rig.cam1.fy)};
  r.f2 = {static_cast<float>(rig.cam2.fx), static_cast<float>(rig.cam2.fy)};
  return pair;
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
  OANET_CHECK(near_line_min >= 0 && near_line_min <= near_line_max && near_line_max <= 0.9,
              "the near-line range must satisfy 0 <= --near-line-min <= --near-line-max <= 0.9, "
              "got [",
              near_line_min, ", ", near_line_max, "]");
  // Above 10 px the finest keypoints' noise would reach the label band of a typical camera.
  OANET_CHECK(noise_min >= 0 && noise_min <= noise_max && noise_max <= 10,
              "the noise range must satisfy 0 <= --noise-min <= --noise-max <= 10 (pixels), got [",
              noise_min, ", ", noise_max, "]");
}

SynthOptions easy_synth_options() {
  SynthOptions o;
  o.outlier_min = 0.10;
  o.near_line_min = o.near_line_max = 0;
  return o;
}

SyntheticPair synthesize_pair_with_kinds(const SynthOptions& options, std::int64_t index) {
  std::mt19937_64 rng(pair_seed(options.seed, index));
  const SynthRig rig = random_rig(rng);
  const Labeller label = labeller_of(rig);
  const std::int64_t n =
      options.min_points + uniform_index(rng, options.points - options.min_points + 1);
  const double outlier_fraction = uniform(rng, options.outlier_min, options.outlier_max);
  // Keep at least 8 true matches so every pair has a defined pose.
  const std::int64_t n_out = std::min<std::int64_t>(
      n - kMinCorrespondences, std::llround(outlier_fraction * static_cast<double>(n)));
  const std::int64_t n_near = std::clamp<std::int64_t>(
      std::llround(uniform(rng, options.near_line_min, options.near_line_max) *
                   static_cast<double>(n - n_out)),
      0, n - n_out - kMinCorrespondences);
  const double sigma = uniform(rng, options.noise_min, options.noise_max);
  const SideChannelLaws laws = random_laws(rng);
  std::vector<Correspondence> matches(static_cast<std::size_t>(n - n_out - n_near));
  for (Correspondence& c : matches) add_true_match(rng, rig, sigma, laws, c);
  for (std::int64_t i = 0; i < n_near; ++i) {
    Correspondence c;
    if (!add_near_line(rng, label, laws, c)) add_true_match(rng, rig, sigma, laws, c);
    matches.push_back(c);
  }
  const std::vector<Correspondence> wrong = off_line_matches(rng, label, sigma, laws, n_out);
  matches.insert(matches.end(), wrong.begin(), wrong.end());
  // Real dumps list matches in keypoint order, not inliers first.
  for (std::int64_t i = n - 1; i > 0; --i)
    std::swap(matches[static_cast<std::size_t>(i)],
              matches[static_cast<std::size_t>(uniform_index(rng, i + 1))]);
  return to_pair(rig, label, matches);
}

PairRecord synthesize_pair(const SynthOptions& options, std::int64_t index) {
  return synthesize_pair_with_kinds(options, index).record;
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
