// The data types every backend of the model shares: a batch as the published collate_fn builds it,
// what a forward returns, what a training step reports, and the interface the trainer, the
// evaluator and `--compare-cpu` drive — implemented by the CPU reference (host/reference) and by
// the Vulkan network (layers/). Only data types live here; no numerics.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/pair_frames.h"
#include "host/core/parameters.h"

namespace oanet {

inline constexpr int kVirtualPoints = 400;  // 20×20 grid for the geometry loss

// One batch, float32, cropped to a common N (never padded). Row-major throughout.
struct Batch {
  std::int64_t batch = 0;          // B
  std::int64_t points = 0;         // N
  std::int64_t side_channels = 0;  // s
  // xs are in the Hartley frames of `frames` in fundamental mode, and virt on the F of those.
  std::vector<float> xs;       // B×N×4 (x1, y1, x2, y2), normalized by the intrinsics
  std::vector<float> ys;       // B×N ground-truth episym distance (label: inlier if < obj_geod_th)
  std::vector<float> sides;    // B×N×s ([ratio], [mutual] or [ratio, mutual])
  std::vector<float> Rs;       // B×9 ground-truth rotation, row-major
  std::vector<float> ts;       // B×3 ground-truth unit translation
  std::vector<float> virt;     // B×400×4 virtual correspondences on the true E
  // Fundamental mode: B entries, each pair's K and T, which take the network's F back to the E
  // the logged L2 loss compares (host/geometry/fundamental.h); empty in essential mode.
  std::vector<PairFrames> frames;
};

struct StageOutput {
  std::vector<double> logits;  // B×N
  std::vector<double> e_hat;   // B×9, unit norm, row-major E (sign arbitrary); in fundamental
                               // mode the F of the Hartley frames
};

struct ForwardResult {
  std::vector<StageOutput> stages;  // stage 0 first; inference uses the last
  std::int64_t degenerate_samples = 0;  // eight-point problems without a unique answer
};

struct StageLosses {
  double classif = 0;    // loss_classif × balanced classification loss
  double geo = 0;        // loss_essential × clamped geometry loss (0 before the schedule starts)
  double l2 = 0;         // logged only
  double precision = 0;  // predicted = logit > 0
  double recall = 0;
  double loss = 0;       // classif + geo (geo counted only once active)
};

struct AdamConfig {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

struct AdamState {
  std::vector<float> m;  // parameters-sized
  std::vector<float> v;
  std::int64_t step = 0;  // updates applied so far
};

struct StepReport {
  std::vector<StageLosses> stages;
  double loss_total = 0;
  std::int64_t degenerate_samples = 0;  // counted over all stages
  bool skipped = false;                 // NaN/Inf gradient: the update was not applied
};

// What the trainer, evaluator and check-parity drive. Parameters are in the layout of
// build_model_tables(config()).
class ModelBackend {
 public:
  virtual ~ModelBackend() = default;
  virtual std::string name() const = 0;  // "cpu" or the Vulkan device name
  virtual const ModelConfig& config() const = 0;

  virtual void set_state(const ModelState<float>& state) = 0;
  virtual ModelState<float> state() const = 0;
  virtual void set_adam_state(const AdamState& adam) = 0;
  virtual AdamState adam_state() const = 0;

  // Eval mode uses running statistics; train mode uses batch statistics and updates them.
  virtual ForwardResult forward(const Batch& batch, bool training) = 0;
  // Train-mode forward, losses of every stage, backward, then (unless a gradient is not finite)
  // one Adam update. |step| is the 0-based global step (selects the geometry-loss schedule).
  virtual StepReport train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                                const AdamConfig& adam) = 0;
  // d loss_total / d parameters of the last train_step (parameters layout).
  virtual std::vector<float> gradients() const = 0;
};

}  // namespace oanet
