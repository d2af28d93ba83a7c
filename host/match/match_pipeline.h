// The match pipeline that `oanet match` and oanet::Matcher both run: putative correspondences →
// the ratio/mutual filter and side channels of the checkpoint's config → coordinates normalized
// by K → OANet (eval mode, batch 1, the last stage) → per-match logit, weight relu(tanh(logit))
// and inlier flag logit > 0 (§1.8 of the reference doc) → E and, by recoverPose, R and t (the
// published eval: without RANSAC on the top 10% by logit, with RANSAC on logit ≥ 0).
// A fundamental-mode model (ModelConfig::use_fundamental) sees each image's pixel points
// Hartley-normalized instead (§5.3) and its F_n is taken back to pixels, F = T1ᵀ F_n T0; with
// the intrinsics, E = K1ᵀ F K0 and the pose follow as above. Without intrinsics (CameraPair
// absent) only a fundamental-mode model runs, and the result is F alone.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "host/core/model_api.h"
#include "host/data/dataset.h"
#include "host/data/sift_matching.h"
#include "host/eval/pose_estimation.h"
#include "host/match/intrinsics.h"
#include "host/match/putative_matches.h"

namespace oanet {

struct MatchSettings {
  SiftOptions sift;     // features per image; max_size > 0: SIFT on the image downscaled
  DataOptions filters;  // use_ratio / use_mutual (host/match/match_filters.h)
  bool ransac = false;  // E by RANSAC on the network's inliers instead of the network's E
  RansacOptions ransac_options;
};

struct MatchTimings {   // milliseconds
  double features = 0;  // loading and SIFT, both images
  double matching = 0;  // nearest neighbours, ratio, mutual
  double network = 0;   // the OANet forward
  double geometry = 0;  // E/F, RANSAC, recoverPose
};

struct MatchResult {
  PutativeMatches putative;
  std::vector<int> used;              // the putative matches the network saw (after the filter)
  std::vector<float> xs;              // used×4: the network's input coordinates (x0, y0, x1, y1)
  std::vector<float> calibrated_xs;   // used×4 normalized by K (empty without intrinsics)
  std::vector<double> logits;         // per used match: last-stage logit
  std::vector<double> weights;        // relu(tanh(logit))
  std::vector<bool> inlier;           // logit > 0
  std::vector<bool> ransac_inlier;    // with MatchSettings::ransac: RANSAC's epipolar inliers
  bool fundamental = false;           // the model runs in fundamental mode (Hartley frames)
  bool calibrated = false;            // K known: E, R, t are set (else F alone)
  std::array<double, 9> E{};          // row-major, normalized coordinates, unit norm (RANSAC's with
                                      // MatchSettings::ransac, else network_E)
  std::array<double, 9> network_E{};  // the network's own E (last stage; in fundamental mode
                                      // K1ᵀ F K0)
  std::array<double, 9> F{};          // row-major, pixels of the original images, unit norm
  PoseEstimate pose;                  // R, t (X1 = R X0 + t, unit t); pose.ok false: not recovered
  std::string pose_failure;           // why pose.ok is false (host/match/pose_check.h); "" when ok
  MatchTimings timings;
  std::int64_t inliers() const;
};

// Filters |putative| with |settings.filters| (TooFewMatches when fewer than 8 remain), runs
// |model| and the geometry. |where| names the pair in errors.
MatchResult match_putative(ModelBackend& model, const PutativeMatches& putative,
                           const std::optional<CameraPair>& cameras, const MatchSettings& settings,
                           const std::string& where);

// match_putative in three steps, so that many pairs share one forward (oanet match --pairs):
// prepare_pair filters and normalizes, run_network_batch runs the network once over pairs of the
// same N, finish_pair takes the output to E/F and the pose.
struct PreparedPair {
  MatchResult result;        // putative, used, xs, calibrated_xs, fundamental, calibrated
  std::vector<float> sides;  // used×s side channels
  std::optional<CameraPair> cameras;
  PairFrames frames;  // fundamental mode: the Hartley frames (and K where known)
  std::string where;
  StageOutput output;  // the last stage's logits (N) and e_hat (9), from run_network_batch
  std::int64_t points() const { return static_cast<std::int64_t>(result.used.size()); }
};

// |config|: the model's (its mode decides the coordinates).
PreparedPair prepare_pair(const ModelConfig& config, const PutativeMatches& putative,
                          const std::optional<CameraPair>& cameras, const MatchSettings& settings,
                          const std::string& where);

// One eval forward of B = |pairs|.size() samples, all with the same N and |side_channels|; each
// pair's output and its share of the time (timings.network: the batch's time / B). Sample b of a
// batch sees only its own points (the norms and softmaxes are per sample), so its output is the
// B = 1 forward's up to the backend's summation order.
void run_network_batch(ModelBackend& model, const std::vector<PreparedPair*>& pairs,
                       std::int64_t side_channels);

MatchResult finish_pair(PreparedPair&& pair, const MatchSettings& settings);

// One pair of match_putative_batch.
struct PutativePair {
  PutativeMatches putative;
  std::optional<CameraPair> cameras;
  std::string where;  // names the pair in errors
};

// match_putative on each pair, in the order given, with the pairs of one size (after the filter)
// through one forward as one batch: one device submission where a single match_putative makes
// one per pair. A batch larger than the device or host holds is a ShapeTooLarge naming its pairs.
std::vector<MatchResult> match_putative_batch(ModelBackend& model,
                                              const std::vector<PutativePair>& pairs,
                                              const MatchSettings& settings);

// From two images (cv::imread colour, any size): SIFT, nearest neighbours, then match_putative.
MatchResult match_images(ModelBackend& model, const cv::Mat& image0, const cv::Mat& image1,
                         const std::optional<CameraPair>& cameras, const MatchSettings& settings,
                         const std::string& name0, const std::string& name1);

}  // namespace oanet
