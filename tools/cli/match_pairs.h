// oanet match over many pairs: the lines of a pairs file (--pairs: 2, 22 or 38 fields,
// host/data/pairs_file.h) or the pairs made from a folder (--images DIR --exhaustive or
// --sequential K: host/match/pair_lists.h), run by host/match/collection_matching.h (features
// once per image, batched network). One JSON per pair (host/match/match_report.h) in DIR, a
// summary (DIR/summary.json and stdout: extractions per image, time per stage) and, for the pairs
// with ground truth, the published evaluation (the `oanet eval` table, DIR/eval_report.json). A
// pair with too few matches is reported and skipped; any other bad input stops the run.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "backends/model_loading.h"
#include "host/data/pairs_file.h"
#include "host/match/default_model.h"
#include "host/match/match_pipeline.h"

namespace oanet::cli {

inline constexpr int kDefaultCacheMib = 1024;  // about 1000 images of 2000 SIFT features

struct PairsRun {
  std::string pairs_file;  // empty: the pairs are made from |images|
  std::string images;      // empty: <folder of the pairs file>/images
  std::string out;
  bool exhaustive = false;  // every pair of the folder's images
  int sequential = 0;       // > 0: each image with its next K
  int batch = 0;            // pairs per forward; 0: default_batch of the device
  int cache_mib = kDefaultCacheMib;
  int threads = 0;  // extraction threads; 0: every core
};

// The pairs of |run|: its pairs file's lines, or the list made from its folder.
std::vector<PairEntry> pairs_of(const PairsRun& run);

// Pairs per forward by default: the CPU reference runs a batch no faster per pair than one pair
// at a time, Vulkan does (docs/matching.md, "Many pairs").
int default_batch(ModelBackend& backend);

// |open| opens a checkpoint on the command's device with its side-channel options.
int match_pairs(const PairsRun& run, const std::vector<PairEntry>& pairs, const MatchModels& models,
                const std::function<backends::LoadedModel(const std::string&)>& open,
                const MatchSettings& settings);

}  // namespace oanet::cli
