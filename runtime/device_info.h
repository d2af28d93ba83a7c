// What the runtime knows about one Vulkan physical device: identity, the limits kernels are sized
// by, and memory heaps. Filled once from the driver; never assumed (lavapipe: 32 KiB shared memory,
// subgroup 8, 128-byte push constants, 128 MiB per storage binding).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/vulkan_api.h"

namespace oanet::rt {

struct MemoryHeapInfo {
  std::uint64_t size_bytes = 0;
  bool device_local = false;
};

struct DeviceInfo {
  std::uint32_t index = 0;  // position in vkEnumeratePhysicalDevices
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  std::string driver_name, driver_info;
  std::uint32_t vendor_id = 0, device_id = 0, driver_version = 0;  // as the driver reports them
  std::uint32_t api_version = 0;
  std::uint32_t subgroup_size = 0;
  // VkSubgroupFeatureFlags usable in compute shaders (0 when compute has no subgroup operations).
  std::uint32_t compute_subgroup_operations = 0;
  std::uint32_t max_shared_memory_bytes = 0;
  std::uint32_t max_workgroup_size[3] = {0, 0, 0};
  std::uint32_t max_workgroup_invocations = 0;
  std::uint32_t max_workgroup_count[3] = {0, 0, 0};
  std::uint32_t max_push_constants_bytes = 0;
  std::uint32_t max_storage_buffer_range = 0;
  std::uint64_t max_memory_allocation_bytes = 0;
  std::uint64_t min_storage_buffer_offset_alignment = 1;
  // Uniform texel buffers of RGBA32F quads (the texel operands of runtime/matmul.h): 0 elements
  // when the format cannot be read so.
  std::uint32_t max_texel_buffer_elements = 0;
  std::uint64_t min_texel_buffer_offset_alignment = 1;
  // What ranges of float16 elements (rt::Element) need: storage buffers of them
  // (storageBuffer16BitAccess, enabled on the device when present) and RGBA16F uniform texel
  // buffers (the same limits as RGBA32F's). Both: supports_float16().
  bool float16_storage = false;
  bool float16_texels = false;
  bool supports_float16() const { return float16_missing().empty(); }
  // What of those this device lacks ("" when nothing).
  std::string float16_missing() const;
  // VK_NV_cooperative_matrix fragments of float16 A and B with float32 accumulators in subgroup
  // scope, usable in compute shaders, with the shaderFloat16 and vulkanMemoryModel features their
  // kernels need (Vulkan 1.2; all enabled on the device when present): the M×N×K shape the
  // cooperative matmul uses (16x16x16 where listed; runtime/matmul_cooperative.h), zeros where the
  // device has none. (VK_KHR_cooperative_matrix is newer than Debian 12's headers and glslang.)
  struct FragmentShape {
    std::uint32_t m = 0, n = 0, k = 0;
  };
  FragmentShape cooperative_matrix;
  bool supports_cooperative_matrix() const { return cooperative_matrix.m > 0; }
  // The device features the cooperative matmul's kernels need, chained from |head()|: queried by
  // query_device_info, enabled by the context where supports_cooperative_matrix().
  struct CooperativeFeatures {
    CooperativeFeatures();
    CooperativeFeatures(const CooperativeFeatures&) = delete;  // the chain points into itself
    CooperativeFeatures& operator=(const CooperativeFeatures&) = delete;
    void* head() { return &cooperative; }
    bool all() const;  // every one reported
    void enable_all();
    VkPhysicalDeviceCooperativeMatrixFeaturesNV cooperative;
    VkPhysicalDeviceShaderFloat16Int8Features float16;
    VkPhysicalDeviceVulkanMemoryModelFeatures memory_model;
  };
  std::uint64_t non_coherent_atom_size = 1;
  float timestamp_period_ns = 0.0f;  // 0: no compute timestamps
  bool push_descriptors = false;     // VK_KHR_push_descriptor
  std::vector<MemoryHeapInfo> heaps;
};

// "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other".
const char* device_type_name(VkPhysicalDeviceType type);
// "1.3.230".
std::string api_version_string(std::uint32_t version);

// Reads every field of DeviceInfo from |device| of |instance|.
DeviceInfo query_device_info(VkInstance instance, VkPhysicalDevice device, std::uint32_t index);

// Lists every physical device (creates and destroys a bare instance). Throws DeviceUnavailable when
// there is no loader or no driver.
std::vector<DeviceInfo> list_devices();

// The device to use: |selector| (OANET_DEVICE) is a decimal index or a case-insensitive substring of
// the name; empty means the best type (discrete > integrated > virtual > CPU > other, first on
// ties). Throws DeviceUnavailable when |devices| is empty or |selector| matches nothing.
std::size_t select_device(const std::vector<DeviceInfo>& devices, const std::string& selector);

}  // namespace oanet::rt
