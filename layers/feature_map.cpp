#include "layers/feature_map.h"

namespace oanet::layers {

FeatureBuffer allocate_feature(rt::Context& context, std::uint32_t batch, std::uint32_t channels,
                               std::uint32_t length) {
  FeatureBuffer f;
  f.buffer = allocate_floats(context, std::uint64_t(batch) * channels * length);
  f.batch = batch;
  f.channels = channels;
  f.length = length;
  return f;
}

rt::Buffer allocate_floats(rt::Context& context, std::uint64_t count, rt::BufferUsage usage) {
  return context.allocate(count * sizeof(float), usage);
}

}  // namespace oanet::layers
