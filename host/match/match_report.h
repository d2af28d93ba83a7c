// What `oanet match` writes about one pair: a JSON document with everything (the images, the
// options, every keypoint, every match the network saw with its logit, weight and inlier flag,
// E, F, R, t and the timings) and a short human summary.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "host/match/intrinsics_sources.h"
#include "host/match/match_pipeline.h"

namespace oanet {

struct MatchContext {
  std::string image0, image1;  // paths as given
  cv::Size size0, size1;       // original image sizes
  std::optional<CameraPair> cameras;
  std::string checkpoint;
  std::string device;  // the backend's description
  MatchSettings settings;
  KSource source0 = KSource::kGiven, source1 = KSource::kGiven;  // where each K came from
  std::string detail0, detail1;  // how (the EXIF tags, the prior's formula)
  std::string model_choice;      // why this checkpoint ran (host/match/default_model.h)
};

nlohmann::json match_report_json(const MatchResult& result, const MatchContext& context);

// Writes match_report_json to |path| atomically (base/atomic_file.h).
void write_match_report(const MatchResult& result, const MatchContext& context,
                        const std::string& path);

// A few lines: matches, inliers, where K came from and which model ran in which mode, E/F, R and
// t (rotation angle and translation direction), timings.
std::string match_summary(const MatchResult& result, const MatchContext& context);

}  // namespace oanet
