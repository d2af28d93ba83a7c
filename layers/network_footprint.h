// What a VulkanNetwork of a shape (B, N) will need, known before anything is allocated: the device
// bytes of its buffers and its largest single buffer (every kernel binds whole maps, so that is the
// largest binding). VulkanBackend checks both against the device's limits first, so a shape that
// cannot run fails at once with the sizes and the limits, instead of after gigabytes were
// allocated or deep inside graph recording.
#pragma once
#include <cstdint>
#include <string>

#include "host/core/config.h"
#include "base/error.h"
#include "layers/precision.h"
#include "runtime/device_info.h"

namespace oanet::layers {

struct NetworkFootprint {
  std::uint64_t device_bytes = 0;          // the network's buffers, without the model arenas
  std::uint64_t largest_buffer_bytes = 0;  // one map, bound whole by its kernels
  std::string largest_buffer;              // which, e.g. "the pooling maps (B·K·N floats)"
};

// Mirrors the allocations of VulkanNetwork and its layers (tests/layers/test_network_footprint
// holds it to the real figure).
NetworkFootprint network_footprint(const ModelConfig& config, std::uint32_t batch,
                                   std::uint32_t points, Precision precision);

// Throws ShapeTooLarge (base/error.h) when the largest buffer exceeds maxStorageBufferRange or
// maxMemoryAllocationSize, or the footprint exceeds |available_bytes|. The message names the
// shape, each size and the largest N that would fit at this batch.
void check_network_fits(const ModelConfig& config, std::uint32_t batch, std::uint32_t points,
                        Precision precision, const rt::DeviceInfo& device,
                        std::uint64_t available_bytes);

}  // namespace oanet::layers
