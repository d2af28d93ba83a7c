#include "host/eval/eval_report.h"

#include <cstdio>
#include <numbers>
#include <sstream>

#include "base/atomic_file.h"
#include "host/core/json_text.h"

namespace oanet {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

// |text| left-aligned in |width| columns: printf's %-Ns counts bytes, and "∩" takes three.
std::string padded(const std::string& text, std::size_t width) {
  std::size_t columns = 0;
  for (const char c : text) columns += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return text + std::string(width > columns ? width - columns : 0, ' ');
}

std::string error_json(const PoseError& e) {
  return "{\"rotation_deg\": " + json_number(degrees(e.rotation)) +
         ", \"translation_deg\": " + json_number(degrees(e.translation)) + "}";
}

std::string method_json(const MethodSummary& m) {
  std::ostringstream o;
  o << "{\"name\": " << json_string(m.name) << ", \"map5\": " << json_number(m.accuracy.map5)
    << ", \"map10\": " << json_number(m.accuracy.map10)
    << ", \"map20\": " << json_number(m.accuracy.map20)
    << ", \"accuracy_below_deg\": {";
  for (std::size_t b = 0; b < m.accuracy.cumulative.size(); ++b)
    o << (b ? ", " : "") << "\"" << kAccuracyEdgesDeg[b + 1]
      << "\": " << json_number(m.accuracy.cumulative[b]);
  o << "}, \"median_pose_error_deg\": " << json_number(m.accuracy.median_deg)
    << ", \"median_rotation_error_deg\": " << json_number(m.median_rotation_deg)
    << ", \"median_translation_error_deg\": " << json_number(m.median_translation_deg) << "}";
  return o.str();
}

// A pair's median in pixels, or null where the method gave no F or the pair has no inlier.
std::string pixels_json(const EpipolarError& e, const PairFundamental& f) {
  return e.has_f && f.inliers > 0 ? json_number(e.median_px) : "null";
}

std::string pair_fundamental_json(const PairResult& r) {
  const PairFundamental& f = *r.fundamental;
  std::ostringstream o;
  o << "{\"inliers\": " << f.inliers;
  if (r.has_network)
    o << ", \"network_px\": " << pixels_json(f.network, f)
      << ", \"network_ransac_px\": " << pixels_json(f.network_ransac, f);
  o << ", \"ratio_ransac_px\": " << pixels_json(f.ratio_ransac, f)
    << ", \"ransac_px\": " << pixels_json(f.ransac, f)
    << ", \"ground_truth_px\": " << pixels_json(f.ground_truth, f) << "}";
  return o.str();
}

std::string fundamental_json(const EvalReport& rep) {
  std::ostringstream o;
  o << "{\"pairs\": " << rep.fundamental_pairs
    << ", \"pairs_without_inliers\": " << rep.fundamental_pairs_without_inliers
    << ", \"ransac_threshold_px\": " << json_number(kFundamentalRansacThreshold)
    << ", \"ransac_confidence\": " << json_number(kFundamentalRansacConfidence)
    << ", \"methods\": [";
  for (std::size_t i = 0; i < rep.fundamental.size(); ++i) {
    const FundamentalSummary& m = rep.fundamental[i];
    o << (i ? ",\n    " : "\n    ") << "{\"name\": " << json_string(m.name)
      << ", \"pairs\": " << m.pairs << ", \"pairs_without_f\": " << m.pairs_without_f
      << ", \"median_px\": " << (m.pairs ? json_number(m.median_px) : "null")
      << ", \"mean_px\": " << (m.pairs ? json_number(m.mean_px) : "null") << "}";
  }
  o << "\n  ]}";
  return o.str();
}

std::string pair_json(const PairResult& r) {
  std::ostringstream o;
  o << "{\"index\": " << r.index << ", \"points\": " << r.points
    << ", \"ransac\": " << error_json(r.ransac);
  if (r.has_network) {
    o << ", \"network\": " << error_json(r.network)
      << ", \"network_ransac\": " << error_json(r.network_ransac);
    if (r.has_ratio_test) o << ", \"network_ratio_ransac\": " << error_json(r.network_ratio_ransac);
    o << ", \"precision\": " << json_number(r.classification.precision)
      << ", \"recall\": " << json_number(r.classification.recall)
      << ", \"f_score\": " << json_number(r.classification.f_score);
  }
  if (r.fundamental) o << ", \"fundamental\": " << pair_fundamental_json(r);
  return o.str() + "}";
}

constexpr std::size_t kNameColumns = 23;

std::string fundamental_table(const EvalReport& rep) {
  std::ostringstream o;
  char line[256];
  o << "F against the ground truth (" << rep.fundamental_pairs
    << " pairs): each pair's median symmetric epipolar distance of its true inliers, pixels\n";
  std::snprintf(line, sizeof line, "%10s %10s %8s\n", "median", "mean", "no F");
  o << padded("method", kNameColumns) << line;
  for (const FundamentalSummary& m : rep.fundamental) {
    std::snprintf(
        line, sizeof line, "%10s %10s %8lld\n", m.pairs ? fixed(m.median_px, 3).c_str() : "-",
        m.pairs ? fixed(m.mean_px, 3).c_str() : "-", static_cast<long long>(m.pairs_without_f));
    o << padded(m.name, kNameColumns) << line;
  }
  o << "F-RANSAC: findFundamentalMat, " << kFundamentalRansacThreshold << " px, confidence "
    << kFundamentalRansacConfidence;
  if (rep.has_network) o << "; OANet's on logit >= " << rep.protocol.logit_threshold;
  o << "; ratio's on ratio < " << rep.protocol.ratio_threshold << "\n";
  if (rep.fundamental_pairs_without_inliers)
    o << "  (" << rep.fundamental_pairs_without_inliers
      << " pairs with no true inlier are in no row)\n";
  return o.str();
}

}  // namespace

std::string format_eval_table(const EvalReport& rep) {
  std::ostringstream o;
  char line[256];
  o << "Pose estimation on " << rep.data_path << " (" << rep.pairs << " pairs)\n";
  if (!rep.checkpoint.empty()) o << "Model: " << rep.checkpoint << "\n";
  std::snprintf(line, sizeof line, "%8s %8s %8s %10s %10s\n", "mAP@5", "mAP@10", "mAP@20",
                "med.R(°)", "med.t(°)");
  o << padded("method", kNameColumns) << line;
  for (const MethodSummary& m : rep.methods) {
    std::snprintf(line, sizeof line, "%8s %8s %8s %10s %10s\n",
                  fixed(100 * m.accuracy.map5, 2).c_str(), fixed(100 * m.accuracy.map10, 2).c_str(),
                  fixed(100 * m.accuracy.map20, 2).c_str(), fixed(m.median_rotation_deg, 2).c_str(),
                  fixed(m.median_translation_deg, 2).c_str());
    o << padded(m.name, kNameColumns) << line;
  }
  if (rep.has_network) {
    o << "RANSAC on the network's matches with logit >= " << rep.protocol.logit_threshold;
    if (rep.has_ratio_test)
      o << "; \"∩ ratio\": those of them with ratio < " << rep.protocol.ratio_threshold
        << " (the network sees every match)";
    o << "\n";
    o << "Inlier classification (logit > 0): precision " << fixed(100 * rep.precision, 2)
      << "%, recall " << fixed(100 * rep.recall, 2) << "%, F " << fixed(100 * rep.f_score, 2)
      << "%\n";
    if (rep.pairs_without_predictions || rep.pairs_without_inliers)
      o << "  (" << rep.pairs_without_predictions << " pairs with no predicted inlier and "
        << rep.pairs_without_inliers << " with no true inlier count as precision/recall 0)\n";
  }
  if (!rep.fundamental.empty()) o << "\n" << fundamental_table(rep);
  return o.str();
}

std::string eval_report_json(const EvalReport& rep) {
  std::ostringstream o;
  o << "{\n  \"data\": " << json_string(rep.data_path);
  if (!rep.checkpoint.empty()) o << ",\n  \"checkpoint\": " << json_string(rep.checkpoint);
  o << ",\n  \"pairs\": " << rep.pairs
    << ",\n  \"protocol\": {\"ransac_threshold\": 0.001, \"ransac_probability\": 0.999, "
       "\"top_fraction_without_ransac\": 0.1, \"inlier_threshold_episym\": "
    << json_number(rep.protocol.geod_th)
    << ", \"ransac_logit_threshold\": " << json_number(rep.protocol.logit_threshold)
    << ", \"ratio_test_threshold\": " << json_number(rep.protocol.ratio_threshold) << "},\n"
    << "  \"methods\": [";
  for (std::size_t i = 0; i < rep.methods.size(); ++i)
    o << (i ? ",\n    " : "\n    ") << method_json(rep.methods[i]);
  o << "\n  ]";
  if (rep.has_network) {
    o << ",\n  \"classification\": {\"precision\": " << json_number(rep.precision)
      << ", \"recall\": " << json_number(rep.recall)
      << ", \"f_score\": " << json_number(rep.f_score)
      << ", \"pairs_without_predictions\": " << rep.pairs_without_predictions
      << ", \"pairs_without_inliers\": " << rep.pairs_without_inliers << "}";
  }
  if (!rep.fundamental.empty()) o << ",\n  \"fundamental\": " << fundamental_json(rep);
  o << ",\n  \"per_pair\": [";
  for (std::size_t i = 0; i < rep.per_pair.size(); ++i)
    o << (i ? ",\n    " : "\n    ") << pair_json(rep.per_pair[i]);
  o << "\n  ]\n}\n";
  return o.str();
}

void write_eval_report_json(const EvalReport& report, const std::string& path) {
  write_file_atomically(path, eval_report_json(report));
}

}  // namespace oanet
