#include "host/match/match_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "base/atomic_file.h"

namespace oanet {
namespace {

template <std::size_t K>
nlohmann::json matrix(const std::array<double, K>& a) {
  return nlohmann::json(std::vector<double>(a.begin(), a.end()));
}

nlohmann::json points(const std::vector<cv::Point2f>& p) {
  nlohmann::json out = nlohmann::json::array();
  for (const cv::Point2f& q : p) out.push_back({q.x, q.y});
  return out;
}

nlohmann::json image(const std::string& path, const cv::Size& size,
                     const std::optional<Intrinsics>& K, KSource source,
                     const std::string& detail) {
  nlohmann::json j = {{"path", path}, {"width", size.width}, {"height", size.height}};
  if (K) j["K"] = matrix(*K);
  j["K_source"] = k_source_name(source);
  if (!detail.empty()) j["K_detail"] = detail;
  return j;
}

const char* mode_name(const MatchResult& r) { return r.fundamental ? "fundamental" : "essential"; }

std::string k_line(const std::string& image, KSource source, const std::string& detail) {
  std::string line = image + ": ";
  switch (source) {
    case KSource::kGiven:
      return line + "given";
    case KSource::kExif:
      return line + "EXIF (" + detail + ")";
    case KSource::kPrior:
      return line + "prior (" + detail + ")";
    case KSource::kNone:
      break;
  }
  return line + "none";
}

nlohmann::json matches(const MatchResult& r) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t k = 0; k < r.used.size(); ++k) {
    const auto m = static_cast<std::size_t>(r.used[k]);
    nlohmann::json j = {{"index0", r.putative.index0[m]},
                        {"index1", r.putative.index1[m]},
                        {"logit", r.logits[k]},
                        {"weight", r.weights[k]},
                        {"inlier", static_cast<bool>(r.inlier[k])}};
    if (!r.putative.ratio.empty()) j["ratio"] = r.putative.ratio[m];
    if (!r.putative.mutual.empty()) j["mutual"] = r.putative.mutual[m] > 0.5f;
    if (!r.ransac_inlier.empty()) j["ransac_inlier"] = static_cast<bool>(r.ransac_inlier[k]);
    out.push_back(j);
  }
  return out;
}

nlohmann::json settings(const MatchSettings& s) {
  nlohmann::json j = {{"features", s.sift.features},
                      {"max_size", s.sift.max_size},
                      {"use_ratio", s.filters.use_ratio},
                      {"use_mutual", s.filters.use_mutual},
                      {"ransac", s.ransac}};
  if (s.ransac)
    j["ransac_options"] = {{"threshold", s.ransac_options.threshold},
                           {"probability", s.ransac_options.probability},
                           {"iterations", s.ransac_options.iterations}};
  return j;
}

double rotation_angle_deg(const std::array<double, 9>& R) {
  const double c = std::clamp((R[0] + R[4] + R[8] - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180 / std::numbers::pi;
}

}  // namespace

nlohmann::json match_report_json(const MatchResult& r, const MatchContext& c) {
  nlohmann::json j;
  j["images"] = {image(c.image0, c.size0, c.cameras ? std::optional(c.cameras->K0) : std::nullopt,
                       c.source0, c.detail0),
                 image(c.image1, c.size1, c.cameras ? std::optional(c.cameras->K1) : std::nullopt,
                       c.source1, c.detail1)};
  j["checkpoint"] = c.checkpoint;
  if (!c.model_choice.empty()) j["model_choice"] = c.model_choice;
  j["device"] = c.device;
  j["mode"] = mode_name(r);
  j["calibrated"] = r.calibrated;
  j["settings"] = settings(c.settings);
  j["keypoints0"] = points(r.putative.keypoints0);
  j["keypoints1"] = points(r.putative.keypoints1);
  j["putative_matches"] = r.putative.size();
  j["matches"] = matches(r);
  j["inliers"] = r.inliers();
  j["F"] = matrix(r.F);
  if (r.calibrated) {
    j["E"] = matrix(r.E);
    j["pose"] = {{"ok", r.pose.ok}};
    if (!r.pose.ok) j["pose"]["reason"] = r.pose_failure;
    if (r.pose.ok) {
      j["pose"]["R"] = matrix(r.pose.R);
      j["pose"]["t"] = matrix(r.pose.t);
      j["pose"]["cheirality_inliers"] = r.pose.inliers;
      j["pose"]["points_used"] = r.pose.used;
    }
  }
  j["timings_ms"] = {{"features", r.timings.features},
                     {"matching", r.timings.matching},
                     {"network", r.timings.network},
                     {"geometry", r.timings.geometry}};
  return j;
}

void write_match_report(const MatchResult& result, const MatchContext& context,
                        const std::string& path) {
  write_file_atomically(path, match_report_json(result, context).dump(1) + "\n");
}

std::string match_summary(const MatchResult& r, const MatchContext& c) {
  char line[512];
  std::string out;
  std::snprintf(line, sizeof line, "%s <-> %s: %zu + %zu keypoints, %zu putative matches, %zu to "
                "the network, %lld inliers (logit > 0)\n", c.image0.c_str(), c.image1.c_str(),
                r.putative.keypoints0.size(), r.putative.keypoints1.size(), r.putative.size(),
                r.used.size(), static_cast<long long>(r.inliers()));
  out += line;
  out += "K: " + k_line("image 0", c.source0, c.detail0) + "; " +
         k_line("image 1", c.source1, c.detail1) + "\n";
  out += "model: " + c.checkpoint + " (" + mode_name(r) + " mode" +
         (c.model_choice.empty() ? "" : ", " + c.model_choice) + ")\n";
  if (r.calibrated && r.pose.ok) {
    std::snprintf(line, sizeof line, "pose%s: rotation %.2f deg, t direction (%.3f, %.3f, %.3f), "
                  "%lld cheirality inliers\n", c.settings.ransac ? " (RANSAC)" : "",
                  rotation_angle_deg(r.pose.R), r.pose.t[0], r.pose.t[1], r.pose.t[2],
                  static_cast<long long>(r.pose.inliers));
    out += line;
  } else if (r.calibrated) {
    out += "pose: not recovered: " + r.pose_failure + "\n";
  } else {
    out += "no intrinsics: fundamental mode, F in pixels (no pose)\n";
  }
  std::snprintf(line, sizeof line, "time: features %.0f ms, matching %.0f ms, network %.0f ms, "
                "geometry %.0f ms (%s)\n", r.timings.features, r.timings.matching,
                r.timings.network, r.timings.geometry, c.device.c_str());
  out += line;
  return out;
}

}  // namespace oanet
