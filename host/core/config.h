// Model and loss configuration with the published defaults (core/config.py of the reference).
#pragma once
#include <string>

namespace oanet {

// Upper limits of the topology. They keep every size derived from a configuration (stages,
// blocks, tensor shapes, parameter counts) far inside int and 64-bit arithmetic, so that no
// computation on a validated configuration can overflow; the memory a model needs is checked
// against the machine in validate(). The published models use C 128, K 500, depth 12.
inline constexpr int kMaxNetChannels = 1 << 16;
inline constexpr int kMaxClusters = 1 << 20;
inline constexpr int kMaxNetDepth = 1 << 12;

// Topology. K (clusters) is baked into the weights (BN(K), K×K conv); N is free.
struct ModelConfig {
  int net_channels = 128;  // C
  int clusters = 500;      // K
  int net_depth = 12;      // split evenly over the iter_num + 1 stages
  int iter_num = 1;        // refinement stages after the first
  int side_channels = 0;   // s: 0, 1 ([ratio] or [mutual]) or 2 ([ratio, mutual])
  // The frame of the network's inputs and E (published use_fundamental): false, points normalised
  // by the intrinsics and E essential; true, points Hartley-normalised per image from pixels and
  // E a fundamental matrix in those frames (oanet-implementation.md §5.3). Not topology, but a
  // checkpoint must carry it so that eval and match prepare its inputs as it was trained.
  bool use_fundamental = false;

  int stages() const { return iter_num + 1; }
  int depth_per_stage() const { return net_depth / (iter_num + 1); }
  // PointCN / OAFilter blocks in each of l1_1, l2, l1_2.
  int blocks_per_part() const { return depth_per_stage() / 2; }
  // Stage 0 sees [x1 y1 x2 y2 sides]; later stages add [residual, weight] of the previous one.
  int stage_input_channels(int stage) const { return 4 + side_channels + (stage > 0 ? 2 : 0); }
  // "weights_init" for stage 0, "weights_iter.<i-1>" after.
  std::string stage_prefix(int stage) const {
    return stage == 0 ? "weights_init" : "weights_iter." + std::to_string(stage - 1);
  }
  // Throws oanet::Error naming the field and the reason if the configuration cannot describe a
  // network, or the network's weights, gradients and Adam moments would not fit this machine.
  void validate() const;
};

struct LossConfig {
  double obj_geod_th = 1e-4;          // inlier if ground-truth episym < this
  double geo_loss_margin = 0.1;       // clamp of the per-point geometry loss
  double loss_classif = 1.0;          // weight of the balanced classification loss
  double loss_essential = 0.5;        // weight of the geometry loss once active
  int loss_essential_init_iter = 20000;  // step (0-based) from which the geometry term is on
};

}  // namespace oanet
