// oanet eval DATA.h5 [--checkpoint CKPT.h5]: the published test protocol — the network without
// and with RANSAC, and the RANSAC-only baseline on the same pairs — as a table and a JSON report.
#include <cstdio>
#include <memory>
#include <string>

#include "host/core/checkpoint.h"
#include "host/core/error.h"
#include "host/data/batching.h"
#include "host/data/dataset.h"
#include "host/eval/eval_report.h"
#include "host/eval/evaluator.h"
#include "tools/cli/args.h"
#include "tools/cli/backend_factory.h"
#include "tools/cli/commands.h"
#include "tools/cli/progress.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// The model of |path| on |device| (tools/cli/backend_factory.h); its side channels must be the
// ones the data options give.
std::unique_ptr<ModelBackend> open_backend(const DeviceChoice& device, const std::string& path,
                                           const Dataset& data) {
  const Checkpoint checkpoint = load_checkpoint(path);
  OANET_CHECK(checkpoint.config.side_channels == data.side_channels(), path, ": the model takes ",
              checkpoint.config.side_channels, " side channels but --use_ratio ",
              data.options().use_ratio, " --use_mutual ", data.options().use_mutual, " give ",
              data.side_channels(), ": pass the options the model was trained with");
  BackendSelection selection = make_backend(device, checkpoint.config);
  std::fprintf(stderr, "model %s (step %lld) on %s\n", path.c_str(),
               static_cast<long long>(checkpoint.global_step), selection.note.c_str());
  selection.backend->set_state(checkpoint.state);
  return std::move(selection.backend);
}

// Batch size 1 (no crop), eval mode, the last stage's logits and E.
PairPrediction predict(ModelBackend& backend, const Sample& sample) {
  const ForwardResult result = backend.forward(make_batch({sample}, 0), false);
  OANET_CHECK(!result.stages.empty(), "the model returned no stage output");
  const StageOutput& last = result.stages.back();
  PairPrediction p;
  p.logits = last.logits;
  for (int i = 0; i < 9; ++i)
    p.e[static_cast<std::size_t>(i)] = last.e_hat[static_cast<std::size_t>(i)];
  return p;
}

// What `oanet eval` is configured by; the initializers are the defaults.
struct EvalOptions {
  std::string data, checkpoint, json;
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
  add_data_options(app, o.filters);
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
  const Dataset data(o.data, o.filters);
  std::unique_ptr<ModelBackend> backend =
      o.checkpoint.empty() ? nullptr : open_backend(o.device, o.checkpoint, data);
  const std::int64_t n =
      o.max_pairs > 0 ? std::min<std::int64_t>(o.max_pairs, data.size()) : data.size();

  Evaluator evaluator(data.path(), o.loss.obj_geod_th);
  ProgressBar bar("eval", n, "pairs");
  for (std::int64_t i = 0; i < n; ++i) {
    const Sample sample = data.pair(i);
    if (backend) {
      try {
        evaluator.add(sample, predict(*backend, sample));
      } catch (const ShapeTooLarge& e) {
        throw e.in(oanet::detail::concat(data.path(), ": pair ", i));
      }
    } else
      evaluator.add_baseline(sample);
    bar.update(i + 1);
  }
  bar.finish();
  const EvalReport report = evaluator.report();
  std::fputs(format_eval_table(report).c_str(), stdout);
  if (!backend) std::puts("(RANSAC baseline only: pass --checkpoint to evaluate a model)");
  if (!o.json.empty()) {
    write_eval_report_json(report, o.json);
    std::printf("wrote %s\n", o.json.c_str());
  }
  return kExitOk;
}

}  // namespace oanet::cli
