// oanet eval DATA.h5 [--checkpoint CKPT.h5 | --baseline-only]: the published test protocol — the
// network without and with RANSAC (also on its matches that pass the ratio test), and the
// RANSAC-only baseline on the same pairs — and each method's F against the ground truth in pixels
// (host/eval/fundamental_error.h), as tables and a JSON report, and on request the
// logit-threshold curve (host/eval/threshold_curve.h). Without --checkpoint the shipped model runs
// (host/match/default_model.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "backends/model_loading.h"
#include "base/error.h"
#include "host/core/distinct_outputs.h"
#include "host/data/dataset.h"
#include "host/eval/eval_report.h"
#include "host/eval/evaluator.h"
#include "host/eval/prediction_file.h"
#include "host/eval/threshold_curve.h"
#include "host/match/default_model.h"
#include "host/match/match_filters.h"
#include "host/train/threshold_curve_plot.h"
#include "host/train/validation.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// What `oanet eval` is configured by; the initializers are the defaults.
struct EvalOptions {
  std::string data, checkpoint, json, save_predictions, pr_curve, pr_curve_png;
  bool baseline_only = false;
  double logit_threshold = kPublishedLogitThreshold;
  backends::DeviceChoice device;
  int use_ratio = kFromCheckpoint, use_mutual = kFromCheckpoint;
  bool use_fundamental = false;
  LossConfig loss;  // obj_geod_th only: the ground-truth inlier threshold
  std::int64_t max_pairs = 0;  // 0: all
};

void declare_options(CLI::App& app, EvalOptions& o) {
  app.add_option("DATA", o.data, "the .h5 data set")->required();
  add_option(app, "checkpoint", o.checkpoint,
             "model checkpoint (.h5); empty: $OANET_MODEL, else the shipped model "
             "(docs/models.md)");
  add_flag(app, "baseline-only", o.baseline_only,
           "run no model: the RANSAC baseline alone (not with --checkpoint or "
           "--save-predictions)");
  add_device_option(app, o.device);
  add_option(app, "json", o.json, "also write the report as JSON to this path");
  add_option(app, "save-predictions", o.save_predictions,
             "also write every stage's logits and E and the final E/F of each pair to this HDF5 "
             "file (docs/data.md, 'Predictions')");
  add_side_channel_options(app, o.use_ratio, o.use_mutual);
  add_fundamental_option(app, o.use_fundamental);
  add_option(app, "max-pairs", o.max_pairs, "evaluate only the first N pairs (0: all)");
  add_option(app, "logit-threshold", o.logit_threshold,
             "the RANSAC rows take the matches with logit >= T (published: 0); pick T on a "
             "validation dump (--pr-curve), never on the evaluation data")
      ->check(finite_number(-std::numeric_limits<double>::infinity(), false));
  add_option(app, "pr-curve", o.pr_curve,
             "also write the logit-threshold curve as CSV to this path: per threshold t (-4 to 4 "
             "by 0.5, and T) the inliers' precision/recall/F at logit > t and RANSAC's mAP on "
             "logit >= t, alone and with the ratio test");
  add_option(app, "pr-curve-png", o.pr_curve_png, "also draw that curve into this PNG");
  add_inlier_threshold_option(app, o.loss);
}

void check_usage(const EvalOptions& o) {
  if (!o.baseline_only) return;
  if (!o.pr_curve.empty() || !o.pr_curve_png.empty() ||
      o.logit_threshold != kPublishedLogitThreshold)
    throw UsageError("oanet eval: --logit-threshold, --pr-curve and --pr-curve-png select the "
                     "network's matches by their logits and --baseline-only runs no network: "
                     "drop one of them");
  if (!o.checkpoint.empty())
    throw UsageError("oanet eval: --baseline-only runs no model, --checkpoint names one: drop "
                     "one of them");
  if (!o.save_predictions.empty())
    throw UsageError("oanet eval: --save-predictions needs a model and --baseline-only runs "
                     "none (the RANSAC baseline predicts nothing): drop one of them");
}

// --checkpoint, else the shipped model; the error of a missing one also names --baseline-only.
std::string checkpoint_to_evaluate(const EvalOptions& o) {
  if (!o.checkpoint.empty()) return resolve_checkpoint(o.checkpoint);
  try {
    return resolve_checkpoint(std::nullopt);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) +
                "; or pass --checkpoint CKPT.h5, or --baseline-only for the RANSAC baseline "
                "alone");
  }
}

// The model to evaluate with the side channels it needs (match_filters: from its training unless
// given); its mode applies by itself (a checkpoint records use_fundamental), so --use_fundamental
// only has to agree with it.
backends::LoadedModel open_model(const EvalOptions& o) {
  backends::LoadedModel model =
      backends::load_model(checkpoint_to_evaluate(o), o.device, o.use_ratio, o.use_mutual);
  const bool fundamental = model.backend->config().use_fundamental;
  OANET_CHECK(!o.use_fundamental || fundamental, model.checkpoint,
              ": --use_fundamental was given but the model is an essential-mode model "
              "(/config use_fundamental 0): drop the option");
  model.filters.use_fundamental = fundamental;
  std::fprintf(stderr, "model %s (step %lld, %s mode) on %s\n", model.checkpoint.c_str(),
               static_cast<long long>(model.step), fundamental ? "fundamental" : "essential",
               model.device.c_str());
  return model;
}

// The data options of the baseline alone: as given, side channels unused.
DataOptions baseline_filters(const EvalOptions& o) {
  DataOptions filters;
  filters.use_ratio = o.use_ratio == kFromCheckpoint ? 0 : o.use_ratio;
  filters.use_mutual = o.use_mutual == kFromCheckpoint ? 0 : o.use_mutual;
  filters.use_fundamental = o.use_fundamental;
  return filters;
}

}  // namespace

int cmd_eval(const Args& args) {
  CLI::App app("Evaluate on DATA (published OANet HDF5 layout) with the published protocol: "
               "without RANSAC (network E, top 10% by logit, recoverPose), with RANSAC (logit >= "
               "0, findEssentialMat threshold 0.001, prob 0.999), with RANSAC on those of them "
               "with ratio < 0.8 (the network sees every match) and the RANSAC-only baseline; "
               "mAP@5/10/20 and precision/recall/F; and each method's F against the ground truth "
               "(the network's, F-RANSAC on its matches, on the ratio-test matches and on all): "
               "the median symmetric epipolar distance of the true inliers in pixels. Without "
               "--checkpoint: $OANET_MODEL, else the shipped model; --baseline-only runs the "
               "baseline alone.",
               "oanet eval");
  configure_command(app);
  EvalOptions o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  check_usage(o);
  std::optional<backends::LoadedModel> model;
  if (!o.baseline_only) model.emplace(open_model(o));
  check_outputs_are_not_inputs(
      {{"--json", o.json},
       {"--save-predictions", o.save_predictions},
       {"--pr-curve", o.pr_curve},
       {"--pr-curve-png", o.pr_curve_png}},
      {{"DATA", o.data}, {"the checkpoint", model ? model->checkpoint : ""}});
  const Dataset data(o.data, model ? model->filters : baseline_filters(o));
  const std::int64_t n =
      o.max_pairs > 0 ? std::min<std::int64_t>(o.max_pairs, data.size()) : data.size();

  std::optional<PredictionWriter> writer;
  if (!o.save_predictions.empty())
    writer.emplace(o.save_predictions,
                   PredictionFileInfo{data.path(), model->checkpoint,
                                      model->filters.use_fundamental,
                                      model->backend->config().stages()});
  EvalProtocol protocol;
  protocol.geod_th = o.loss.obj_geod_th;
  protocol.logit_threshold = o.logit_threshold;
  protocol.ratio_threshold = data.options().ratio_threshold;  // --use_ratio 1's ratio test
  protocol.threshold_curve = !o.pr_curve.empty() || !o.pr_curve_png.empty();
  Evaluator evaluator(data.path(), protocol);
  ProgressBar bar("eval", n, "pairs");
  for (std::int64_t i = 0; i < n; ++i) {
    const Sample sample = data.pair(i);
    if (model) {
      try {
        const ForwardResult result = model->backend->forward(single_pair_batch(sample), false);
        if (writer) writer->append(make_saved_prediction(sample, result));
        evaluator.add(sample, last_stage_prediction(result));
      } catch (const ShapeTooLarge& e) {
        throw e.in(oanet::detail::concat(data.path(), ": pair ", i));
      }
    } else {
      evaluator.add_baseline(sample);
    }
    bar.update(i + 1);
  }
  bar.finish();
  if (writer) writer->commit();
  EvalReport report = evaluator.report();
  if (model) report.checkpoint = model->checkpoint;
  std::fputs(format_eval_table(report).c_str(), stdout);
  if (!model) std::puts("(RANSAC baseline only: --baseline-only)");
  if (!report.curve.empty()) std::fputs(format_threshold_curve(report.curve).c_str(), stdout);
  if (!o.json.empty()) {
    write_eval_report_json(report, o.json);
    std::printf("wrote %s\n", o.json.c_str());
  }
  if (writer) std::printf("wrote %s\n", o.save_predictions.c_str());
  if (!o.pr_curve.empty()) {
    write_threshold_curve_csv(report.curve, o.pr_curve);
    std::printf("wrote %s\n", o.pr_curve.c_str());
  }
  if (!o.pr_curve_png.empty()) {
    write_threshold_curve_plot(report.curve, std::filesystem::path(data.path()).filename(),
                               o.pr_curve_png);
    std::printf("wrote %s\n", o.pr_curve_png.c_str());
  }
  return kExitOk;
}

}  // namespace oanet::cli
