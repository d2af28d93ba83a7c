// oanet match --pairs PAIRS.txt --out DIR: every pair of a pairs file (lines of 2, 22 or 38
// fields: host/data/pairs_file.h). One JSON per pair (host/match/match_report.h) in DIR, a
// summary (DIR/summary.json and stdout) and, for the pairs with ground truth, the published
// evaluation (the `oanet eval` table, DIR/eval_report.json). A pair with too few matches is
// reported and skipped; any other bad input stops the run.
#pragma once
#include <string>
#include <vector>

#include "host/data/pairs_file.h"
#include "host/match/match_pipeline.h"
#include "tools/cli/match_model.h"

namespace oanet::cli {

struct PairsRun {
  std::string pairs_file;
  std::string images;  // empty: <folder of the pairs file>/images
  std::string out;
};

// |pairs|: read_pairs_file_without_ground_truth(run.pairs_file).
int match_pairs(const PairsRun& run, const std::vector<PairEntry>& pairs, MatchModel& model,
                const MatchSettings& settings);

}  // namespace oanet::cli
