// oanet eval DATA.h5 [--checkpoint CKPT.h5]: the published test protocol — the network without
// and with RANSAC, and the RANSAC-only baseline on the same pairs — as a table and a JSON report.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "host/core/checkpoint.h"
#include "host/core/error.h"
#include "host/data/dataset.h"
#include "host/eval/eval_report.h"
#include "host/eval/evaluator.h"
#include "host/eval/prediction_file.h"
#include "host/train/validation.h"
#include "tools/cli/args.h"
#include "tools/cli/backend_factory.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// The data options the model of |checkpoint| needs: its side channels must be the ones the
// options give, and its mode applies by itself (a checkpoint records use_fundamental), so
// --use_fundamental only has to agree with it.
DataOptions options_for_model(const Checkpoint& checkpoint, const std::string& path,
                              DataOptions filters) {
  OANET_CHECK(checkpoint.config.side_channels == filters.side_channels(), path,
              ": the model takes ", checkpoint.config.side_channels,
              " side channels but --use_ratio ", filters.use_ratio, " --use_mutual ",
              filters.use_mutual, " give ", filters.side_channels(),
              ": pass the options the model was trained with");
  OANET_CHECK(!filters.use_fundamental || checkpoint.config.use_fundamental, path,
              ": --use_fundamental was given but the model is an essential-mode model "
              "(/config use_fundamental 0): drop the option");
  filters.use_fundamental = checkpoint.config.use_fundamental;
  return filters;
}

// The model of |checkpoint| on |device| (tools/cli/backend_factory.h).
std::unique_ptr<ModelBackend> open_backend(const DeviceChoice& device, const std::string& path,
                                           const Checkpoint& checkpoint) {
  BackendSelection selection = make_backend(device, checkpoint.config);
  std::fprintf(stderr, "model %s (step %lld, %s mode) on %s\n", path.c_str(),
               static_cast<long long>(checkpoint.global_step),
               checkpoint.config.use_fundamental ? "fundamental" : "essential",
               selection.note.c_str());
  selection.backend->set_state(checkpoint.state);
  return std::move(selection.backend);
}

// What `oanet eval` is configured by; the initializers are the defaults.
struct EvalOptions {
  std::string data, checkpoint, json, save_predictions;
  DeviceChoice device;
  DataOptions filters;
  LossConfig loss;  // obj_geod_th only: the ground-truth inlier threshold
  std::int64_t max_pairs = 0;  // 0: all
};

void declare_options(CLI::App& app, EvalOptions& o) {
  app.add_option("DATA", o.data, "the .h5 data set")->required();
  add_option(app, "checkpoint", o.checkpoint,
             "model checkpoint (.h5); empty: RANSAC baseline only");
  add_device_option(app, o.device);
  add_option(app, "json", o.json, "also write the report as JSON to this path");
  add_option(app, "save-predictions", o.save_predictions,
             "also write every stage's logits and E and the final E/F of each pair to this HDF5 "
             "file (docs/data.md, 'Predictions'); needs --checkpoint");
  add_data_options(app, o.filters);
  add_fundamental_option(app, o.filters.use_fundamental);
  add_option(app, "max-pairs", o.max_pairs, "evaluate only the first N pairs (0: all)");
  add_inlier_threshold_option(app, o.loss);
}

}  // namespace

int cmd_eval(const Args& args) {
  CLI::App app("Evaluate on DATA (published OANet HDF5 layout) with the published protocol: "
               "without RANSAC (network E, top 10% by logit, recoverPose), with RANSAC (logit >= "
               "0, findEssentialMat threshold 0.001, prob 0.999) and the RANSAC-only baseline; "
               "mAP@5/10/20 and precision/recall/F. Without --checkpoint only the baseline runs.",
               "oanet eval");
  configure_command(app);
  EvalOptions o;
  declare_options(app, o);
  if (!parse_command_line(app, args)) return kExitOk;
  if (!o.save_predictions.empty() && o.checkpoint.empty())
    throw UsageError("oanet eval: --save-predictions needs --checkpoint (the RANSAC baseline "
                     "predicts nothing)");
  std::unique_ptr<ModelBackend> backend;
  DataOptions filters = o.filters;
  if (!o.checkpoint.empty()) {
    const Checkpoint checkpoint = load_checkpoint(o.checkpoint);
    filters = options_for_model(checkpoint, o.checkpoint, o.filters);
    backend = open_backend(o.device, o.checkpoint, checkpoint);
  }
  const Dataset data(o.data, filters);
  const std::int64_t n =
      o.max_pairs > 0 ? std::min<std::int64_t>(o.max_pairs, data.size()) : data.size();

  std::optional<PredictionWriter> writer;
  if (!o.save_predictions.empty())
    writer.emplace(o.save_predictions,
                   PredictionFileInfo{data.path(), o.checkpoint, filters.use_fundamental,
                                      backend->config().stages()});
  Evaluator evaluator(data.path(), o.loss.obj_geod_th);
  ProgressBar bar("eval", n, "pairs");
  for (std::int64_t i = 0; i < n; ++i) {
    const Sample sample = data.pair(i);
    if (backend) {
      try {
        const ForwardResult result = backend->forward(single_pair_batch(sample), false);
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
  const EvalReport report = evaluator.report();
  std::fputs(format_eval_table(report).c_str(), stdout);
  if (!backend) std::puts("(RANSAC baseline only: pass --checkpoint to evaluate a model)");
  if (!o.json.empty()) {
    write_eval_report_json(report, o.json);
    std::printf("wrote %s\n", o.json.c_str());
  }
  if (writer) std::printf("wrote %s\n", o.save_predictions.c_str());
  return kExitOk;
}

}  // namespace oanet::cli
