#include "host/match/match_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "base/error.h"
#include "host/data/dump_file.h"
#include "host/data/real_pair_dump.h"
#include "host/geometry/fundamental.h"
#include "host/match/intrinsics_sources.h"
#include "host/match/pose_check.h"

namespace oanet {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The published loader's filter (host/data/dataset.cpp): ratio < threshold compared in float32,
// mutual > 0.5.
std::vector<int> filter_matches(const PutativeMatches& m, const DataOptions& o,
                                const std::string& where) {
  OANET_CHECK(o.use_ratio == 0 || !m.ratio.empty(), where, ": use_ratio ", o.use_ratio,
              " needs each match's ratio, and none was given");
  OANET_CHECK(o.use_mutual == 0 || !m.mutual.empty(), where, ": use_mutual ", o.use_mutual,
              " needs each match's mutual flag, and none was given");
  std::vector<int> used;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (o.use_ratio == 1 && !(m.ratio[i] < static_cast<float>(o.ratio_threshold))) continue;
    if (o.use_mutual == 1 && !(m.mutual[i] > 0.5f)) continue;
    used.push_back(static_cast<int>(i));
  }
  if (static_cast<std::int64_t>(used.size()) < kMinCorrespondences)
    throw TooFewMatches(detail::concat(
        where, ": only ", used.size(), " of ", m.size(), " putative matches",
        (o.use_ratio == 1 || o.use_mutual == 1) ? " pass the ratio/mutual filter" : "",
        ", at least ", kMinCorrespondences,
        " are needed (are the images of the same scene? more SIFT features may help)"));
  return used;
}

// N×4 (x0, y0, x1, y1) of the used matches, normalized by each image's K.
std::vector<float> normalized_coordinates(const PutativeMatches& m, const std::vector<int>& used,
                                          const CameraPair& cameras) {
  std::vector<float> xs;
  xs.reserve(used.size() * 4);
  for (const int i : used) {
    const cv::Point2f p0 = m.keypoints0[static_cast<std::size_t>(m.index0[i])];
    const cv::Point2f p1 = m.keypoints1[static_cast<std::size_t>(m.index1[i])];
    double x0, y0, x1, y1;
    normalize_point(cameras.K0, p0.x, p0.y, x0, y0);
    normalize_point(cameras.K1, p1.x, p1.y, x1, y1);
    xs.insert(xs.end(), {static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(x1),
                         static_cast<float>(y1)});
  }
  return xs;
}

std::vector<float> side_channels(const PutativeMatches& m, const std::vector<int>& used,
                                 const DataOptions& o) {
  std::vector<float> sides;
  for (const int i : used) {
    if (o.use_ratio == 2) sides.push_back(m.ratio[static_cast<std::size_t>(i)]);
    if (o.use_mutual == 2) sides.push_back(m.mutual[static_cast<std::size_t>(i)]);
  }
  return sides;
}

// Eval mode. The ground-truth fields only feed the losses, which inference does not compute;
// they hold a valid placeholder pose so the backends' input checks pass.
ForwardResult run_network(ModelBackend& model, const std::vector<PreparedPair*>& pairs,
                          std::int64_t side_count) {
  OANET_CHECK(!pairs.empty(), "a network batch needs at least one pair");
  Batch b;
  b.batch = static_cast<std::int64_t>(pairs.size());
  b.points = pairs.front()->points();
  b.side_channels = side_count;
  for (const PreparedPair* p : pairs) {
    OANET_CHECK(p->points() == b.points, p->where, ": ", p->points(),
                " matches in a batch of pairs with ", b.points, " (a batch has one N)");
    b.xs.insert(b.xs.end(), p->result.xs.begin(), p->result.xs.end());
    b.sides.insert(b.sides.end(), p->sides.begin(), p->sides.end());
    b.Rs.insert(b.Rs.end(), {1, 0, 0, 0, 1, 0, 0, 0, 1});
    b.ts.insert(b.ts.end(), {1, 0, 0});
  }
  b.ys.assign(static_cast<std::size_t>(b.batch * b.points), 0.f);
  b.virt.assign(static_cast<std::size_t>(b.batch * kVirtualPoints * 4), 0.f);
  ForwardResult result = model.forward(b, false);
  OANET_CHECK(!result.stages.empty(), "the model returned no stage output");
  return result;
}

std::array<double, 9> unit_norm(std::array<double, 9> m) {
  double norm = 0;
  for (const double v : m) norm += v * v;
  norm = std::sqrt(norm);
  if (norm > 0)
    for (double& v : m) v /= norm;
  return m;
}

// Pixel coordinates of the used matches, N×2 per image.
void pixel_coordinates(const PutativeMatches& m, const std::vector<int>& used,
                       std::vector<double>& p0, std::vector<double>& p1) {
  for (const int i : used) {
    const cv::Point2f a = m.keypoints0[static_cast<std::size_t>(m.index0[i])];
    const cv::Point2f b = m.keypoints1[static_cast<std::size_t>(m.index1[i])];
    p0.insert(p0.end(), {a.x, a.y});
    p1.insert(p1.end(), {b.x, b.y});
  }
}

// Fundamental mode (§5.3): each image's pixel points Hartley-normalized, x̂ = T·x.
std::vector<float> hartley_coordinates(const PutativeMatches& m, const std::vector<int>& used,
                                       PairFrames& frames) {
  std::vector<double> p0, p1;
  pixel_coordinates(m, used, p0, p1);
  const auto n = static_cast<std::int64_t>(used.size());
  frames.T1 = hartley_normalization(p0.data(), n);
  frames.T2 = hartley_normalization(p1.data(), n);
  std::vector<float> xs;
  xs.reserve(used.size() * 4);
  for (std::size_t i = 0; i < used.size(); ++i) {
    const auto a = map_point(frames.T1, p0[2 * i], p0[2 * i + 1]);
    const auto b = map_point(frames.T2, p1[2 * i], p1[2 * i + 1]);
    xs.insert(xs.end(), {static_cast<float>(a[0]), static_cast<float>(a[1]),
                         static_cast<float>(b[0]), static_cast<float>(b[1])});
  }
  return xs;
}

void check_mode(const ModelConfig& config, const std::optional<CameraPair>& cameras,
                const MatchSettings& settings, const std::string& where) {
  OANET_CHECK(cameras || config.use_fundamental, where,
              ": no intrinsics, and the model is an essential-mode model, which needs them: give "
              "both images' K (K0 and K1, an intrinsics file or a pairs line with them), or use a "
              "fundamental-mode model (one trained with use_fundamental 1)");
  OANET_CHECK(cameras || !settings.ransac, where,
              ": RANSAC (ransac) estimates E and needs the intrinsics of both images (K0 and K1)");
}

void calibrated_geometry(MatchResult& r, const CameraPair& cameras, const MatchSettings& settings) {
  // float64, as the published protocol computes
  const std::vector<double> x(r.calibrated_xs.begin(), r.calibrated_xs.end());
  if (settings.ransac) {
    // The published eval_decompose mask: logit ≥ max(0, min logit).
    const double threshold = std::max(0.0, *std::min_element(r.logits.begin(), r.logits.end()));
    std::vector<bool> mask(r.logits.size());
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = r.logits[i] >= threshold;
    const RansacPose ransac = ransac_pose(x, mask, settings.ransac_options);
    r.pose = ransac.pose;
    r.ransac_inlier = ransac.inliers;
    if (ransac.pose.ok) r.E = unit_norm(ransac.E);
  } else {
    r.pose = pose_from_network_essential(x, r.logits, r.E);
  }
  r.F = fundamental_from_essential(r.E, cameras.K0, cameras.K1);
}

}  // namespace

std::int64_t MatchResult::inliers() const { return std::count(inlier.begin(), inlier.end(), true); }

PreparedPair prepare_pair(const ModelConfig& config, const PutativeMatches& putative,
                          const std::optional<CameraPair>& cameras, const MatchSettings& settings,
                          const std::string& where) {
  check_putative_matches(putative, where);
  check_mode(config, cameras, settings, where);
  PreparedPair p;
  p.where = where;
  p.cameras = cameras;
  MatchResult& r = p.result;
  r.putative = putative;
  r.fundamental = config.use_fundamental;
  r.calibrated = cameras.has_value();
  r.used = filter_matches(putative, settings.filters, where);
  if (cameras) r.calibrated_xs = normalized_coordinates(putative, r.used, *cameras);
  if (cameras) p.frames.K1 = cameras->K0, p.frames.K2 = cameras->K1;
  if (r.fundamental) {
    try {
      r.xs = hartley_coordinates(putative, r.used, p.frames);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
  } else {
    r.xs = r.calibrated_xs;
  }
  p.sides = side_channels(putative, r.used, settings.filters);
  return p;
}

void run_network_batch(ModelBackend& model, const std::vector<PreparedPair*>& pairs,
                       std::int64_t side_channels) {
  const auto start = Clock::now();
  const ForwardResult result = run_network(model, pairs, side_channels);
  const double share = ms_since(start) / static_cast<double>(pairs.size());
  const StageOutput& last = result.stages.back();
  const auto n = static_cast<std::size_t>(pairs.front()->points());
  OANET_CHECK(last.logits.size() == n * pairs.size() && last.e_hat.size() == 9 * pairs.size(),
              pairs.front()->where, ": the model returned ", last.logits.size(), " logits for ",
              pairs.size(), " pairs of ", n, " matches");
  for (std::size_t b = 0; b < pairs.size(); ++b) {
    StageOutput& out = pairs[b]->output;
    out.logits.assign(last.logits.begin() + static_cast<std::ptrdiff_t>(b * n),
                      last.logits.begin() + static_cast<std::ptrdiff_t>((b + 1) * n));
    out.e_hat.assign(last.e_hat.begin() + static_cast<std::ptrdiff_t>(b * 9),
                     last.e_hat.begin() + static_cast<std::ptrdiff_t>((b + 1) * 9));
    pairs[b]->result.timings.network = share;
  }
}

MatchResult finish_pair(PreparedPair&& p, const MatchSettings& settings) {
  MatchResult r = std::move(p.result);
  OANET_CHECK(p.output.logits.size() == r.used.size() && p.output.e_hat.size() == 9, p.where,
              ": no network output for the pair's ", r.used.size(), " matches");
  r.logits = std::move(p.output.logits);
  r.weights.resize(r.logits.size());
  r.inlier.resize(r.logits.size());
  for (std::size_t i = 0; i < r.logits.size(); ++i) {
    r.weights[i] = std::max(0.0, std::tanh(r.logits[i]));
    r.inlier[i] = r.logits[i] > 0;
  }
  Matrix3x3 e_hat{};
  std::copy(p.output.e_hat.begin(), p.output.e_hat.end(), e_hat.begin());

  const auto start = Clock::now();
  if (r.fundamental) {
    r.F = denormalize_fundamental(e_hat, p.frames.T1, p.frames.T2);  // F_n in pixels
    if (p.cameras) r.network_E = essential_from_fundamental(r.F, p.frames.K1, p.frames.K2);
  } else {
    r.network_E = e_hat;
  }
  r.E = r.network_E;
  if (p.cameras) calibrated_geometry(r, *p.cameras, settings);
  if (p.cameras) r.pose_failure = pose_failure(r), r.pose.ok = r.pose_failure.empty();
  r.timings.geometry = ms_since(start);
  return r;
}

MatchResult match_putative(ModelBackend& model, const PutativeMatches& putative,
                           const std::optional<CameraPair>& cameras, const MatchSettings& settings,
                           const std::string& where) {
  PreparedPair p = prepare_pair(model.config(), putative, cameras, settings, where);
  run_network_batch(model, {&p}, settings.filters.side_channels());
  return finish_pair(std::move(p), settings);
}

std::vector<MatchResult> match_putative_batch(ModelBackend& model,
                                              const std::vector<PutativePair>& pairs,
                                              const MatchSettings& settings) {
  std::vector<PreparedPair> prepared;
  prepared.reserve(pairs.size());
  for (const PutativePair& pair : pairs)
    prepared.push_back(
        prepare_pair(model.config(), pair.putative, pair.cameras, settings, pair.where));
  std::map<std::int64_t, std::vector<PreparedPair*>> by_size;
  std::vector<std::int64_t> sizes;  // the Ns in order of first appearance
  for (PreparedPair& p : prepared) {
    if (!by_size.contains(p.points())) sizes.push_back(p.points());
    by_size[p.points()].push_back(&p);
  }
  for (const std::int64_t n : sizes) {
    const std::vector<PreparedPair*>& group = by_size[n];
    try {
      run_network_batch(model, group, settings.filters.side_channels());
    } catch (const ShapeTooLarge& e) {
      throw e.in(group.size() == 1 ? group.front()->where
                                   : detail::concat(group.size(), " pairs of ", n,
                                                    " matches, the first ", group.front()->where));
    }
  }
  std::vector<MatchResult> out;
  out.reserve(prepared.size());
  for (PreparedPair& p : prepared) out.push_back(finish_pair(std::move(p), settings));
  return out;
}

MatchResult match_images(ModelBackend& model, const cv::Mat& image0, const cv::Mat& image1,
                         const std::optional<CameraPair>& cameras, const MatchSettings& settings,
                         const std::string& name0, const std::string& name1) {
  if (cameras) check_cameras_for_images(*cameras, image0.size(), image1.size(), name0, name1);
  auto start = Clock::now();
  const ImageFeatures k0 = extract_sift(image0, settings.sift, name0);
  const ImageFeatures k1 = extract_sift(image1, settings.sift, name1);
  const double features = ms_since(start);
  start = Clock::now();
  const PutativeMatches putative = nearest_neighbour_matches(k0, k1);
  const double matching = ms_since(start);
  MatchResult r = match_putative(model, putative, cameras, settings, name0 + " / " + name1);
  r.timings.features = features;
  r.timings.matching = matching;
  return r;
}

}  // namespace oanet
