// Parity with the published model (../shared/fixtures/oanet-parity/README.md): load a fixture,
// compare what an implementation produced on its batch with the float64 answers, group by group.
//
// The comparison works on the shared data types (ForwardResult, StepReport, parameter-layout
// gradients and buffers), so every backend — the CPU reference in float or double, the Vulkan
// network through ModelBackend — is checked by the same code. Errors follow the fixture's rules:
// per tensor max|yours − reference| / max|reference|, E up to sign per sample; a gradient tensor
// that is exactly zero by construction (the bias of a conv feeding an InstanceNorm or the pool's
// softmax over points) is measured against 1e-3 of the model's largest gradient; gradients are
// summarized per stage by the maximum and the median over its tensors.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "host/core/config.h"
#include "host/core/model_api.h"
#include "host/core/parameters.h"

namespace oanet::reference {

// The stage-0 modules whose training-mode outputs a fixture stores, in model order.
inline const std::vector<std::string> kParityActivationModules = {
    "conv1", "l1_1", "down1", "l2", "up1", "l1_2", "output"};

struct ParityFixture {
  std::string path;
  ModelConfig config;
  LossConfig loss;
  std::int64_t step = 0;  // a step with both loss terms active, as the fixtures were made
  Batch batch;
  ModelState<float> state;
  // The float64 answers.
  std::vector<StageOutput> eval, train;                     // per stage
  std::map<std::string, std::vector<double>> activations;   // module → B×C×P (stage 0, train)
  std::vector<StageLosses> losses;                          // per stage
  double loss_total = 0;
  std::vector<double> gradients;      // d loss_total / d parameters, parameters layout
  std::vector<double> running_after;  // BatchNorm buffers after the train forward, buffers layout
  std::map<std::string, double> published_float32_error;  // group → the published code's error

  // Reads every size from the file's /config; an error names the file and the missing object.
  static ParityFixture load(const std::string& path);
};

// What one implementation produced on the fixture's batch, from its state.
struct ParityRun {
  ForwardResult eval, train;  // train: the training-mode forward of the step
  std::optional<std::map<std::string, std::vector<double>>> activations;  // when exposed
  StepReport step;                    // losses of the training step
  std::vector<double> gradients;      // d loss_total / d parameters of that step
  std::vector<double> running_after;  // BatchNorm buffers after it
};

// kHalf: an implementation that stores its maps in float16 (the Vulkan network's half mode).
enum class ParityPrecision { kFloat, kDouble, kHalf };

inline constexpr double kParityFloatFactor = 3.0;     // × the published code's float32 error
inline constexpr double kParityFloatFloor = 1e-6;     // never require better in float
inline constexpr double kParityDoubleTolerance = 1e-7;
// Float16 storage: the float rule scaled by the ratio of the unit roundoffs, 2⁻¹¹ / 2⁻²⁴. A
// rounding error propagates in proportion to its unit roundoff, and an implementation that
// rounds only its stored maps to float16 (and computes in float32) rounds at no more places than
// the published float32 code; where the scaled rule exceeds 1 the group's conditioning leaves
// float16 nothing to promise (docs/numerics.md).
inline constexpr double kParityHalfScale = 8192.0;

struct ParityGroup {
  std::string name;                // the fixture's group name ("train/grads/weights_init:median")
  double error = 0;                // ours
  double published_float32_error = 0;
  double tolerance = 0;
  bool compared = true;            // false: the implementation does not expose this group
  bool passed = false;
};

std::vector<ParityGroup> compare_parity(const ParityFixture& fixture, const ParityRun& run,
                                        ParityPrecision precision);
bool all_passed(const std::vector<ParityGroup>& groups);

// Whether the exact gradient of parameter |name| is zero by construction.
bool gradient_is_structurally_zero(const std::string& name);

// Runs a backend on the fixture: eval forward, then one training step (Adam with lr 0, so the
// reported gradients and buffers are those of the fixture's state). No activations.
ParityRun run_backend_parity(ModelBackend& backend, const ParityFixture& fixture);

}  // namespace oanet::reference
