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

// The row pitch of a forward graph's point maps: L rounded up to whole quads, so that every row
// starts on a quad and the QUADS kernels serve every N (VulkanNetwork, "rows padded to quads").
constexpr std::uint32_t quad_pitch(std::uint32_t length) { return (length + 3u) / 4u * 4u; }

// A B×C×L view of (part of) a device buffer. Row (b, c) starts at element (b·C + c)·pitch; the
// elements from L to the pitch are padding, which no kernel reads into a value of the first L.
struct FeatureMap {
  rt::BufferRange range;
  std::uint32_t batch = 0;     // B
  std::uint32_t channels = 0;  // C
  std::uint32_t length = 0;    // L
  std::uint32_t pitch = 0;     // elements from one row to the next; 0: L (packed rows)
  std::uint32_t row_pitch() const { return pitch == 0 ? length : pitch; }
  bool packed() const { return row_pitch() == length; }
  // The elements the map spans, its padding included.
  std::uint64_t count() const { return std::uint64_t(batch) * channels * row_pitch(); }
  bool half() const { return range.element == rt::Element::kFloat16; }
  // Whether every row may be read as aligned quads (the pitch a multiple of 4, the range 16-byte
  // aligned): the QUADS specialization of the row kernels, a quarter of the loads. A kernel
  // that reads a row of L elements then masks its last quad where L is not a multiple of 4.
  bool rows_in_quads() const { return row_pitch() % 4 == 0 && range.offset % 16 == 0; }
  // The map with its padding taken as points (L = the pitch): what the kernels that compute
  // every column alone (the convolutions, copies, the activations, the unpooling softmax) run
  // over, so that they take quads; their padding columns are computed from padding.
  FeatureMap padded() const { return {range, batch, channels, row_pitch(), 0}; }
};

// A device buffer holding one B×C×L map at its start. It is allocated for the largest shape its
// network will see (the capacity) and reshaped to the shape being recorded, so one buffer serves
// every (B, N) up to the capacity, and a map's range is exactly B·C·pitch elements.
struct FeatureBuffer {
  rt::Buffer buffer;
  std::uint32_t batch = 0, channels = 0, length = 0, pitch = 0;
  rt::Element element = rt::Element::kFloat32;
  FeatureMap map() const {
    const FeatureMap shape{{}, batch, channels, length, pitch};
    return {rt::element_range(buffer, element, 0, shape.count()), batch, channels, length, pitch};
  }
  bool valid() const { return buffer.valid(); }
  // The map is B×C×|length| with rows |pitch| apart (0: packed) from now on (checked against the
  // buffer's capacity).
  void reshape(std::uint32_t new_batch, std::uint32_t new_length, std::uint32_t new_pitch = 0);
};

FeatureBuffer allocate_feature(rt::Context& context, std::uint32_t batch, std::uint32_t channels,
                               std::uint32_t length, rt::Element element = rt::Element::kFloat32);

// |count| floats of device memory.
rt::Buffer allocate_floats(rt::Context& context, std::uint64_t count,
                           rt::BufferUsage usage = rt::BufferUsage::Device);

}  // namespace oanet::layers
