// `oanet match` over many pairs (--pairs, --images --exhaustive/--sequential): each image's
// features are extracted once (host/match/feature_cache.h) by CPU threads, which also match and
// prepare the pairs, while the calling thread runs the network over batches of pairs with the
// same N and the same model (host/match/match_pipeline.h: run_network_batch), then the geometry.
// Outcomes are delivered in pair order. Which pairs share a batch depends only on the pair list,
// the N of each pair and the batch size, never on thread timing, so a run is reproducible.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "host/match/feature_cache.h"
#include "host/match/intrinsics_sources.h"
#include "host/match/match_pipeline.h"

namespace oanet {

struct CollectionPair {
  std::string path0, path1;
  std::optional<CameraPair> given;  // K from the pairs line
  std::string where;                // names the pair in errors (file and line)
};

struct CollectionModel {
  ModelBackend* backend = nullptr;
  DataOptions filters;  // its use_ratio / use_mutual (host/match/match_filters.h)
};

struct CollectionOptions {
  MatchSettings settings;  // SIFT and RANSAC; the filters are each model's
  int threads = 1;         // extraction and matching threads (≥ 1)
  int batch = 1;           // pairs per forward at most (≥ 1)
  std::size_t cache_bytes = std::size_t{1} << 30;
};

struct PairOutcome {
  std::size_t index = 0;              // into the pair list
  std::optional<MatchResult> result;  // absent: skipped
  std::string skipped;                // why (too few keypoints or matches)
  std::size_t model = 0;              // into the models
  cv::Size size0, size1;
  ImageIntrinsics k0, k1;  // completed (host/match/intrinsics_sources.h)
  std::optional<CameraPair> cameras;
};

struct CollectionStats {
  FeatureCache::Stats cache;  // extraction counts and time (summed over threads)
  double matching_ms = 0;     // nearest neighbours and preparation, summed over threads
  double network_ms = 0;      // the forwards, wall time
  double geometry_ms = 0, output_ms = 0, wall_ms = 0;
  std::int64_t batches = 0, pairs_run = 0;
  int threads = 0;
};

// |models|[0] runs every pair, except that |models|[1], where given (a fundamental-mode model),
// runs the pairs where an image has no K (host/match/default_model.h: model_for_pair).
// |deliver| is called on the calling thread, in pair order. A pair with too few keypoints or
// matches is delivered skipped; any other error stops the run (the threads are joined) and is
// rethrown as an oanet::Error prefixed with the pair's |where|.
CollectionStats match_collection(const std::vector<CollectionPair>& pairs,
                                 const std::vector<CollectionModel>& models,
                                 const CollectionOptions& options,
                                 const std::function<void(PairOutcome&&)>& deliver);

}  // namespace oanet
