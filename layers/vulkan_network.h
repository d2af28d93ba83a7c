// The whole OANet on the device for every batch shape up to a capacity (B_cap, N_cap): the
// stages, their inputs and the host-step buffers are allocated once for the capacity, and every
// map of a shape (B, N) is laid out for that shape at the start of its buffer, so kernels, push
// constants and offsets are those of a network built for (B, N) alone. A forward graph's point
// maps (and its per-point logits, weights and residuals) have rows padded to whole quads
// (quad_pitch(N), layers/feature_map.h), so that every N runs the kernels that read quads and no
// N needs pipelines of its own; a training step's are packed (a B×C×N map is the first B·C·N
// floats), as its backward kernels read them. The command graphs are recorded once per shape over
// those buffers and kept for the most recently used shapes (layers/shape_graphs.h): a shape seen
// again replays its graphs; a new one records graphs but allocates nothing.
//
// Per stage the graph ends a segment after the Gram matrix: the host downloads B×163 values (XwX
// as 81 float pairs, then the non-zero weight count: kGramValues; mapped memory, no copy on UMA
// devices), solves the eigenproblem with host/geometry's eight_point_solve — the CPU reference's
// own code — and writes e (B×9) back, and the next segment
// computes the residual and the next stage. A training step is one graph of stages + 1 segments:
// the last host step also computes the geometry loss and dL/dXwX (eight_point_backward) of every
// stage, and the final segment runs the classification loss, every stage's backward, the NaN
// guard and Adam. Nothing is allocated or recorded again once a graph exists, and what the host
// reads back after a run (logits, loss sums, the NaN flag) lies in mapped HostShared buffers, so
// no staging copy is needed on discrete GPUs either.
#pragma once
#include <memory>
#include <vector>

#include "host/core/model_api.h"
#include "host/geometry/eight_point.h"
#include "layers/model_arenas.h"
#include "layers/oan_block_layer.h"
#include "layers/recorder.h"
#include "layers/shape_graphs.h"
#include "layers/workspace.h"

namespace oanet::layers {

struct NetworkOptions {
  bool profile = false;  // per-node GPU timestamps (Graph::timings)
  Precision precision = Precision::kFast;
  // Data-parallel training: the training graphs make the BatchNorm statistics and the gradients
  // those of the global batch over these ranks (docs/parallel.md). Null: one process.
  parallel::Communicator* ranks = nullptr;
  // Forward graphs with the point maps' rows padded to quads (the default); false: packed, as a
  // training step's, which the tests compare them with.
  bool pad_rows = true;
};

class VulkanNetwork {
 public:
  // Buffers for every shape up to |batch_capacity| × |points_capacity|; the current shape is the
  // capacity until use_shape.
  VulkanNetwork(rt::Context& context, ModelArenas& arenas, const KernelTuning& tuning,
                std::uint32_t batch_capacity, std::uint32_t points_capacity,
                NetworkOptions options = {});
  ~VulkanNetwork();

  std::uint32_t batch_capacity() const { return batch_capacity_; }
  std::uint32_t points_capacity() const { return points_capacity_; }
  // The current shape: what the accessors below describe and activation() reads.
  std::uint32_t batch() const { return batch_; }
  std::uint32_t points() const { return points_; }
  // Makes (batch, points) the current shape (at most the capacity). forward and train_step call
  // it with their batch's shape.
  void use_shape(std::uint32_t batch, std::uint32_t points);
  // Command graphs recorded so far, over every shape (a shape seen again records none).
  std::size_t graphs_recorded() const { return graphs_recorded_; }

  // Eval mode uses the running statistics; train mode the batch statistics, and updates them.
  // Throws oanet::Error when a logit is not finite (check_finite).
  ForwardResult forward(const Batch& batch, bool training);
  // Train-mode forward, losses, backward and (on the device, unless a gradient is not finite)
  // Adam with step t = |adam_step| + 1. Sets |report|.skipped from the device's NaN guard.
  StepReport train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                        const AdamConfig& adam, std::int64_t adam_step);

  // Submits of one training step at the current shape (its train graph's segments; 0 before its
  // first step).
  std::size_t train_step_submits() const;
  // GPU milliseconds per layer (module of each stage, forward and backward, the eight-point
  // kernels, losses, optimizer) in |timings| of the current shape's training step (its
  // last_timings() after a step, or their rt::median_timings over several; empty unless
  // profiling).
  std::vector<std::pair<std::string, double>> train_step_layer_times(
      const std::vector<rt::NodeTiming>& timings) const;
  // GPU timings of the last run of the current shape's graph that ran last (empty unless
  // profiling).
  std::vector<rt::NodeTiming> last_timings() const;
  // Device bytes this network holds (its stored maps, workspace and host-step buffers, sized for
  // the capacity), without the model arenas.
  std::uint64_t device_bytes() const { return device_bytes_; }
  // Module outputs of stage |stage| after the last forward at the current shape (B×C×N etc.),
  // fixture names.
  std::vector<float> activation(int stage, const std::string& module) const;

 private:
  struct Stage;
  // Graphs of this many shapes are kept: training's crops draw N from a few hundred values, and
  // each shape's graphs cost only host memory and descriptor sets.
  static constexpr std::size_t kCachedShapes = 16;

  // The first B·|per_sample| floats of |buffer|: a per-sample buffer packed for the current B.
  rt::BufferRange packed(const rt::Buffer& buffer, std::uint64_t per_sample) const;
  // The row pitch of a forward graph's point maps at the current shape.
  std::uint32_t forward_pitch() const;
  // Reshapes every map to the current shape with rows |pitch| apart, for the graph about to be
  // recorded.
  void lay_out(std::uint32_t pitch);
  void upload_inputs(const Batch& batch);
  // Where the last stage's eight-point solve runs: after the graph (forward only: the backend reads
  // the Gram matrix), or as its final host step followed by the host losses (a training step).
  enum class LastSolve { kAfterGraph, kWithLosses };
  void record_forward(const Recorder& rec, bool training, LastSolve last_solve);
  void record_train_tail(const Recorder& rec, const LossConfig& loss);
  void solve_stage(int stage);
  void host_losses_backward();
  // forward's check: throws naming the stage, point and pair of the first logit that is not
  // finite (from checked finite inputs only an overflow makes one; in half mode, of a float16
  // map). A training step's are the NaN guard's to handle.
  void check_finite(const std::vector<double>& logits, std::size_t stage) const;
  ForwardResult collect_forward();
  std::unique_ptr<rt::Graph> new_graph();
  RankSync rank_sync() const;

  rt::Context& context_;
  ModelArenas& arenas_;
  const KernelTuning& tuning_;
  std::uint32_t batch_capacity_, points_capacity_;
  std::uint32_t batch_, points_;  // the current shape
  struct Layout {
    std::uint32_t batch = 0, points = 0, pitch = 0;
    bool operator==(const Layout&) const = default;
  };
  Layout laid_out_;              // what the maps are reshaped to (the last recording's)
  std::uint32_t ran_pitch_ = 0;  // the row pitch of the graph that ran last (its maps' layout)
  NetworkOptions options_;
  rt::Buffer placeholder_;
  std::unique_ptr<Workspace> workspace_;
  std::unique_ptr<BlockGradients> gradients_;
  // Every per-shape buffer below, and in the stages, the workspace and the gradients, holds the
  // capacity; its shape comments give the packed map of the current shape.
  rt::Buffer xs_, ys_, sides_;  // B×N×4, B×N, B×N×s
  std::vector<std::unique_ptr<Stage>> stages_;
  rt::Buffer nan_flag_, adam_hyper_;  // 1 uint, 6 floats (HostShared)
  rt::Buffer rank_staging_;           // HostShared, with more than one rank (rank_sync_ops.h)

  // Host-step state of the run in progress.
  std::vector<float> virt_, e_gt_;  // B×400×4, B×9
  LossConfig loss_;
  bool geometry_active_ = false;
  std::vector<double> geo_loss_;  // per stage, unweighted

  ShapeGraphCache graphs_{kCachedShapes};
  ShapeGraphs* current_ = nullptr;  // the current shape's graphs (the cache's most recent)
  std::size_t graphs_recorded_ = 0;
  std::uint64_t device_bytes_ = 0;
};

}  // namespace oanet::layers
