// Presenting an EvalReport: a table laid out like the paper's (mAP in percent), and a JSON
// document with every summary figure and the per-pair errors.
#pragma once
#include <string>

#include "host/eval/evaluator.h"

namespace oanet {

// The data set and the checkpoint (when the report names one); columns: method, mAP@5°, mAP@10°,
// mAP@20° (percent), median rotation and translation error (degrees); then, when the network was
// evaluated, the logit threshold of its RANSAC rows and precision/recall/F of its inlier
// classification; then, where pairs were measured, the table "F against the ground truth": per
// method the median and mean over pairs of each pair's median epipolar distance in pixels, and
// the pairs where it gave no F.
std::string format_eval_table(const EvalReport& report);

// "checkpoint" only when the report names one; "fundamental" (and each pair's) only where pairs
// were measured.
std::string eval_report_json(const EvalReport& report);

// Writes eval_report_json to |path| atomically (base/atomic_file.h); throws oanet::Error
// naming the path if it cannot.
void write_eval_report_json(const EvalReport& report, const std::string& path);

}  // namespace oanet
