#include "host/train/model_evaluation.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "base/error.h"
#include "host/train/validation.h"

namespace oanet {
namespace {

std::string method_row(const std::string& name, const MethodSummary& m, const char* prf) {
  char line[256];
  std::snprintf(line, sizeof line, "%-28s %7.1f %7.1f %7.1f %9.2f %9.2f  %s\n", name.c_str(),
                100 * m.accuracy.map5, 100 * m.accuracy.map10, 100 * m.accuracy.map20,
                m.median_rotation_deg, m.median_translation_deg, prf);
  return line;
}

const MethodSummary& method(const EvalReport& report, const std::string& name) {
  for (const MethodSummary& m : report.methods)
    if (m.name == name) return m;
  throw Error(detail::concat("the evaluation of ", report.data_path, " has no method ", name));
}

}  // namespace

EvalReport evaluate_model(ModelBackend& backend, const Dataset& data, double geod_th,
                          const std::function<void(std::int64_t, std::int64_t)>& progress) {
  EvalProtocol protocol;
  protocol.geod_th = geod_th;
  Evaluator evaluator(data.path(), protocol);
  for (std::int64_t i = 0; i < data.size(); ++i) {
    const Sample pair = data.pair(i);
    evaluator.add(pair, predict_pair(backend, pair));
    if (progress) progress(i + 1, data.size());
  }
  return evaluator.report();
}

std::string format_comparison_table(const std::vector<LabelledReport>& reports) {
  OANET_CHECK(!reports.empty() && reports.front().report, "no evaluation to tabulate");
  const EvalReport& first = *reports.front().report;
  std::ostringstream out;
  out << "Pose estimation on " << first.data_path << " (" << first.pairs
      << " pairs; mAP in %, median errors in degrees)\n";
  char header[256];
  std::snprintf(header, sizeof header, "%-28s %7s %7s %7s %9s %9s  %s\n", "method", "mAP@5",
                "mAP@10", "mAP@20", "med.R", "med.t", "inlier P / R / F");
  out << header << std::string(94, '-') << "\n";
  out << method_row("RANSAC (no network)", method(first, kMethodRansac), "");
  for (const LabelledReport& r : reports) {
    OANET_CHECK(r.report && r.report->has_network, "evaluation '", r.label,
                "' has no network output");
    OANET_CHECK(r.report->pairs == first.pairs, "evaluation '", r.label, "' has ",
                r.report->pairs, " pairs, the first ", first.pairs);
    char prf[64];
    std::snprintf(prf, sizeof prf, "%.3f / %.3f / %.3f", r.report->precision, r.report->recall,
                  r.report->f_score);
    out << method_row(r.label + " OANet", method(*r.report, kMethodNetwork), prf);
    out << method_row(r.label + " OANet + RANSAC", method(*r.report, kMethodNetworkRansac), "");
  }
  return out.str();
}

}  // namespace oanet
