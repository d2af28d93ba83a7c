#include "layers/feature_map.h"

#include "base/error.h"

namespace oanet::layers {

void FeatureBuffer::reshape(std::uint32_t new_batch, std::uint32_t new_length,
                            std::uint32_t new_pitch) {
  OANET_CHECK(new_pitch == 0 || new_pitch >= new_length, "feature map: rows of ", new_length,
              " elements cannot be ", new_pitch, " apart");
  const FeatureMap shape{{}, new_batch, channels, new_length, new_pitch};
  OANET_CHECK(shape.count() * rt::element_bytes(element) <= buffer.size_bytes(), "feature map: a ",
              new_batch, "×", channels, "×", new_length, " map (rows ", shape.row_pitch(),
              " apart) does not fit its buffer of ", buffer.size_bytes(),
              " bytes; build the network for the larger shape");
  batch = new_batch;
  length = new_length;
  pitch = new_pitch;
}

FeatureBuffer allocate_feature(rt::Context& context, std::uint32_t batch, std::uint32_t channels,
                               std::uint32_t length, rt::Element element) {
  FeatureBuffer f;
  f.buffer =
      context.allocate(std::uint64_t(batch) * channels * length * rt::element_bytes(element));
  f.element = element;
  f.batch = batch;
  f.channels = channels;
  f.length = length;
  return f;
}

rt::Buffer allocate_floats(rt::Context& context, std::uint64_t count, rt::BufferUsage usage) {
  return context.allocate(count * sizeof(float), usage);
}

}  // namespace oanet::layers
