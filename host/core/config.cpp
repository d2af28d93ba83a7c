#include "host/core/config.h"

#include "base/error.h"
#include "host/core/memory_limit.h"

namespace oanet {
namespace {

// About the number of parameters of the model (build_model_tables counts them exactly, once
// the configuration is known to be valid): per stage, each of the blocks_per_part PointCN pairs
// has two C×C convolutions per part, each OAFilter two C×C and one K×K, the pooling embeddings
// C×K, and the first block of l1_2 widens 2C → C. In double: no overflow whatever the values.
double approximate_parameters(const ModelConfig& c) {
  const double channels = c.net_channels, clusters = c.clusters;
  const double per_stage = c.blocks_per_part() * (6 * channels * channels + clusters * clusters) +
                           2 * channels * clusters + 4 * channels * channels;
  return c.stages() * per_stage;
}

// Training keeps four float32 copies of the parameters: weights, gradients, Adam's m and v.
constexpr double kTrainingBytesPerParameter = 4 * sizeof(float);

}  // namespace

void ModelConfig::validate() const {
  OANET_CHECK(net_channels > 0 && net_channels <= kMaxNetChannels, "net_channels must be in 1..",
              kMaxNetChannels, ", got ", net_channels);
  OANET_CHECK(clusters > 0 && clusters <= kMaxClusters, "clusters must be in 1..", kMaxClusters,
              ", got ", clusters);
  OANET_CHECK(net_depth > 0 && net_depth <= kMaxNetDepth, "net_depth must be in 1..",
              kMaxNetDepth, " (the published models use 12), got ", net_depth);
  OANET_CHECK(iter_num >= 0 && iter_num < net_depth, "iter_num must be in 0..net_depth - 1 = ",
              net_depth - 1, ", got ", iter_num);
  OANET_CHECK(side_channels >= 0 && side_channels <= 2, "side_channels must be 0, 1 or 2, got ",
              side_channels);
  OANET_CHECK(depth_per_stage() >= 2,
              "net_depth / (iter_num + 1) must be at least 2, got net_depth ", net_depth,
              " with iter_num ", iter_num);
  const double bytes = kTrainingBytesPerParameter * approximate_parameters(*this);
  const double memory = static_cast<double>(physical_memory_bytes());
  OANET_CHECK(bytes <= memory, "net_channels ", net_channels, ", clusters ", clusters,
              ", net_depth ", net_depth, " and iter_num ", iter_num, " make a model of about ",
              approximate_parameters(*this), " parameters, whose weights, gradients and Adam "
              "moments need ", bytes / 1e9, " GB: more than the ", memory / 1e9,
              " GB of memory of this machine");
}

}  // namespace oanet
