// The published test protocol (§4) over a data set, independent of the model: it takes each
// pair's last-stage logits and E (from any backend) and accumulates pose errors without RANSAC,
// with RANSAC, with RANSAC on the network's matches that also pass the ratio test, and for the
// RANSAC-only baseline on the same pairs, plus precision/recall/F and, when asked for, the
// logit-threshold curve (threshold_curve.h); and, where the pairs have intrinsics, each method's
// F against the ground truth in pixels (fundamental_error.h).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host/data/dataset.h"
#include "host/eval/fundamental_error.h"
#include "host/eval/match_selection.h"
#include "host/eval/metrics.h"
#include "host/eval/pose_error.h"
#include "host/eval/threshold_curve.h"

namespace oanet {

// The network's output for one pair (batch size 1, so no crop): last stage.
struct PairPrediction {
  std::vector<double> logits;  // N
  std::array<double, 9> e{};   // row-major E, any scale and sign
};

// What an evaluation may set apart from the published protocol; the initializers are the
// published values.
struct EvalProtocol {
  double geod_th = 1e-4;                              // ground-truth inlier: episym < geod_th
  double logit_threshold = kPublishedLogitThreshold;  // the RANSAC rows: logit ≥ it
  double ratio_threshold = kRatioTestThreshold;       // the ratio-test row: also ratio < it
  bool threshold_curve = false;  // also the curve at curve_thresholds(logit_threshold)
};

struct PairResult {
  std::int64_t index = 0;   // pair index in the data file
  std::int64_t points = 0;  // N
  bool has_network = false;
  bool has_ratio_test = false;    // with has_network, when the pair has its ratios
  PoseError network;              // network E, top 10% by logit, recoverPose
  PoseError network_ransac;       // logit ≥ T, findEssentialMat RANSAC, recoverPose
  PoseError network_ratio_ransac;  // logit ≥ T and ratio < the ratio test, RANSAC, recoverPose
  PoseError ransac;               // all correspondences, RANSAC (the baseline)
  Classification classification;  // only with has_network
  std::vector<PairThresholdResult> curve;  // with EvalProtocol::threshold_curve: per threshold
  std::optional<PairFundamental> fundamental;  // where the pair has intrinsics and ratios
};

struct MethodSummary {
  std::string name;
  PoseAccuracy accuracy;  // over max(err_R, err_t) in degrees
  double median_rotation_deg = 0;
  double median_translation_deg = 0;
};

// One method's F over the pairs: the per-pair medians (fundamental_error.h) summarised.
struct FundamentalSummary {
  std::string name;
  std::int64_t pairs = 0;             // pairs with an F and at least one ground-truth inlier
  std::int64_t pairs_without_f = 0;   // pairs where the method gave no F
  double median_px = 0, mean_px = 0;  // of those pairs' medians; 0 when there are none
};

struct EvalReport {
  std::string data_path;
  std::string checkpoint;  // the model evaluated, set by the caller; empty: none named
  EvalProtocol protocol;
  std::int64_t pairs = 0;
  std::vector<MethodSummary> methods;  // network methods first (when evaluated), then RANSAC
  bool has_network = false;
  bool has_ratio_test = false;  // the ratio-test row is among the methods
  double precision = 0, recall = 0, f_score = 0;  // means over pairs
  std::int64_t pairs_without_predictions = 0;     // precision defined as 0 there
  std::int64_t pairs_without_inliers = 0;         // recall defined as 0 there
  std::vector<PairResult> per_pair;
  std::vector<ThresholdPoint> curve;  // with protocol.threshold_curve, ascending thresholds
  // The F against the ground truth: network rows first (when evaluated), then the F-RANSAC
  // baselines, then the ground truth's F; empty when no pair has intrinsics.
  std::vector<FundamentalSummary> fundamental;
  std::int64_t fundamental_pairs = 0;                  // pairs measured
  std::int64_t fundamental_pairs_without_inliers = 0;  // of them; in no row
};

inline constexpr const char* kMethodNetwork = "OANet";
inline constexpr const char* kMethodNetworkRansac = "OANet + RANSAC";
inline constexpr const char* kMethodNetworkRatioRansac = "OANet ∩ ratio + RANSAC";
inline constexpr const char* kMethodRansac = "RANSAC";
inline constexpr const char* kMethodNetworkFRansac = "OANet + F-RANSAC";
inline constexpr const char* kMethodRatioFRansac = "ratio + F-RANSAC";
inline constexpr const char* kMethodFRansac = "F-RANSAC";
inline constexpr const char* kMethodGroundTruthF = "ground truth F";

class Evaluator {
 public:
  explicit Evaluator(std::string data_path, EvalProtocol protocol = {});

  // Evaluates |pair| with the network's output, and the RANSAC baseline on the same pair; the
  // ratio-test row where |pair| has its ratios (a dump's always has; the threshold curve needs
  // them).
  const PairResult& add(const Sample& pair, const PairPrediction& prediction);
  // Evaluates only the RANSAC baseline (no model).
  const PairResult& add_baseline(const Sample& pair);

  // Throws oanet::Error if pairs were added both with and without a network output, or with and
  // without ratios.
  EvalReport report() const;

 private:
  std::string data_path_;
  EvalProtocol protocol_;
  std::vector<PairResult> results_;
};

// Evaluation of one pair (what Evaluator::add stores). |prediction| may be null (baseline only).
PairResult evaluate_pair(const Sample& pair, const PairPrediction* prediction,
                         const EvalProtocol& protocol);

}  // namespace oanet
