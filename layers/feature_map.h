// Device feature maps of the Vulkan network. Legend as in the CPU reference: B (batch),
// C (channels), N (points), K (clusters); a feature map is B×C×L row-major (sample, channel,
// position), L = N for point features and K for cluster features, so the GPU and the CPU
// reference exchange tensors without re-layout. Its elements are float32, or float16 for the
// stored maps of --precision half (FeatureMap::range.element).
#pragma once
#include <cstdint>

#include "runtime/buffer.h"
#include "runtime/context.h"

namespace oanet::layers {

// How a recorded kernel stores into its output map: overwrite it, or add to what it holds
// (residuals, gradients of inputs used twice).
enum class Store { kOverwrite, kAdd };

// A B×C×L view of (part of) a device buffer.
struct FeatureMap {
  rt::BufferRange range;
  std::uint32_t batch = 0;     // B
  std::uint32_t channels = 0;  // C
  std::uint32_t length = 0;    // L
  std::uint64_t count() const { return std::uint64_t(batch) * channels * length; }
  bool half() const { return range.element == rt::Element::kFloat16; }
  // Whether every row may be read as aligned quads (L a multiple of 4, the range 16-byte
  // aligned): the QUADS specialization of the row kernels, a quarter of the loads.
  bool rows_in_quads() const { return length % 4 == 0 && range.offset % 16 == 0; }
};

// A device buffer holding one B×C×L map packed at its start. It is allocated for the largest
// shape its network will see (the capacity) and reshaped to the shape being recorded, so one
// buffer serves every (B, N) up to the capacity, and a map's range is exactly B·C·L elements.
struct FeatureBuffer {
  rt::Buffer buffer;
  std::uint32_t batch = 0, channels = 0, length = 0;
  rt::Element element = rt::Element::kFloat32;
  FeatureMap map() const {
    return {rt::element_range(buffer, element, 0, std::uint64_t(batch) * channels * length), batch,
            channels, length};
  }
  bool valid() const { return buffer.valid(); }
  // The map is B×C×|length| from now on (checked against the buffer's capacity).
  void reshape(std::uint32_t new_batch, std::uint32_t new_length);
};

FeatureBuffer allocate_feature(rt::Context& context, std::uint32_t batch, std::uint32_t channels,
                               std::uint32_t length, rt::Element element = rt::Element::kFloat32);

// |count| floats of device memory.
rt::Buffer allocate_floats(rt::Context& context, std::uint64_t count,
                           rt::BufferUsage usage = rt::BufferUsage::Device);

}  // namespace oanet::layers
