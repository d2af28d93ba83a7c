#include "runtime/device_info.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>

#include "runtime/errors.h"
#include "runtime/instance.h"

namespace oanet::rt {
namespace {

int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool has_extension(VkPhysicalDevice device, const char* name) {
  std::uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data());
  return std::any_of(extensions.begin(), extensions.end(), [&](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

bool compute_queue_has_timestamps(VkPhysicalDevice device) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  for (const auto& f : families)
    if (f.queueFlags & VK_QUEUE_COMPUTE_BIT) return f.timestampValidBits > 0;
  return false;
}

// The fragment shape of the cooperative matmul on |device| (DeviceInfo::cooperative_matrix): the
// extension, its features and those of the kernels (float16 arithmetic, the Vulkan memory model),
// compute support, and a listed float16 × float16 + float32 shape in subgroup scope, 16x16x16
// preferred, else the first listed.
DeviceInfo::FragmentShape cooperative_shape(VkInstance instance, VkPhysicalDevice device,
                                            std::uint32_t api_version) {
  // The features are Vulkan 1.2's, so the instance (the loader's version, at most 1.3) must be too.
  std::uint32_t loader = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&loader);
  if (api_version < VK_API_VERSION_1_2 || loader < VK_API_VERSION_1_2 ||
      !has_extension(device, VK_NV_COOPERATIVE_MATRIX_EXTENSION_NAME))
    return {};
  DeviceInfo::CooperativeFeatures needs;
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, needs.head()};
  vkGetPhysicalDeviceFeatures2(device, &features);
  VkPhysicalDeviceCooperativeMatrixPropertiesNV stages{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_PROPERTIES_NV};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &stages};
  vkGetPhysicalDeviceProperties2(device, &props);
  const auto list = reinterpret_cast<PFN_vkGetPhysicalDeviceCooperativeMatrixPropertiesNV>(
      vkGetInstanceProcAddr(instance, "vkGetPhysicalDeviceCooperativeMatrixPropertiesNV"));
  if (!needs.all() || !(stages.cooperativeMatrixSupportedStages & VK_SHADER_STAGE_COMPUTE_BIT) ||
      !list)
    return {};
  std::uint32_t count = 0;
  list(device, &count, nullptr);
  std::vector<VkCooperativeMatrixPropertiesNV> shapes(
      count, {VK_STRUCTURE_TYPE_COOPERATIVE_MATRIX_PROPERTIES_NV});
  list(device, &count, shapes.data());
  DeviceInfo::FragmentShape chosen;
  for (const VkCooperativeMatrixPropertiesNV& s : shapes) {
    const bool types = s.AType == VK_COMPONENT_TYPE_FLOAT16_NV &&
                       s.BType == VK_COMPONENT_TYPE_FLOAT16_NV &&
                       s.CType == VK_COMPONENT_TYPE_FLOAT32_NV &&
                       s.DType == VK_COMPONENT_TYPE_FLOAT32_NV && s.scope == VK_SCOPE_SUBGROUP_NV;
    if (!types) continue;
    if (chosen.m == 0 || (s.MSize == 16 && s.NSize == 16 && s.KSize == 16))
      chosen = {s.MSize, s.NSize, s.KSize};
  }
  return chosen;
}

}  // namespace

const char* device_type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

std::string api_version_string(std::uint32_t v) {
  return detail::concat(VK_API_VERSION_MAJOR(v), ".", VK_API_VERSION_MINOR(v), ".",
                        VK_API_VERSION_PATCH(v));
}

DeviceInfo::CooperativeFeatures::CooperativeFeatures()
    : cooperative{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_COOPERATIVE_MATRIX_FEATURES_NV, &float16},
      float16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES, &memory_model},
      memory_model{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_MEMORY_MODEL_FEATURES} {}

bool DeviceInfo::CooperativeFeatures::all() const {
  return cooperative.cooperativeMatrix && float16.shaderFloat16 && memory_model.vulkanMemoryModel;
}

void DeviceInfo::CooperativeFeatures::enable_all() {
  cooperative.cooperativeMatrix = VK_TRUE;
  float16.shaderFloat16 = VK_TRUE;
  memory_model.vulkanMemoryModel = VK_TRUE;
}

std::string DeviceInfo::float16_missing() const {
  std::string missing;
  if (!float16_storage) missing = "storageBuffer16BitAccess";
  if (!float16_texels || max_texel_buffer_elements == 0)
    missing += std::string(missing.empty() ? "" : " and ") + "RGBA16F uniform texel buffers";
  return missing;
}

DeviceInfo query_device_info(VkInstance instance, VkPhysicalDevice device, std::uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceMaintenance3Properties maintenance3{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES,
                                              &maintenance3};
  VkPhysicalDeviceProperties basic{};
  vkGetPhysicalDeviceProperties(device, &basic);
  // Vulkan 1.1 devices have subgroup and maintenance3 properties; the driver name needs 1.2.
  const bool has_driver_properties = basic.apiVersion >= VK_API_VERSION_1_2;
  maintenance3.pNext = has_driver_properties ? &driver : nullptr;
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
  vkGetPhysicalDeviceProperties2(device, &props);
  const VkPhysicalDeviceLimits& limits = props.properties.limits;

  DeviceInfo info;
  info.index = index;
  info.name = props.properties.deviceName;
  info.type = props.properties.deviceType;
  info.driver_name = has_driver_properties ? driver.driverName : "unknown";
  info.driver_info = has_driver_properties ? driver.driverInfo : "";
  info.vendor_id = props.properties.vendorID;
  info.device_id = props.properties.deviceID;
  info.driver_version = props.properties.driverVersion;
  info.api_version = props.properties.apiVersion;
  info.subgroup_size = subgroup.subgroupSize;
  info.compute_subgroup_operations =
      (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) ? subgroup.supportedOperations : 0;
  info.max_shared_memory_bytes = limits.maxComputeSharedMemorySize;
  for (int i = 0; i < 3; ++i) {
    info.max_workgroup_size[i] = limits.maxComputeWorkGroupSize[i];
    info.max_workgroup_count[i] = limits.maxComputeWorkGroupCount[i];
  }
  info.max_workgroup_invocations = limits.maxComputeWorkGroupInvocations;
  info.max_push_constants_bytes = limits.maxPushConstantsSize;
  info.max_storage_buffer_range = limits.maxStorageBufferRange;
  info.max_memory_allocation_bytes = maintenance3.maxMemoryAllocationSize;
  info.min_storage_buffer_offset_alignment = limits.minStorageBufferOffsetAlignment;
  VkFormatProperties quads{};
  vkGetPhysicalDeviceFormatProperties(device, VK_FORMAT_R32G32B32A32_SFLOAT, &quads);
  const bool texel_quads = quads.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT;
  info.max_texel_buffer_elements = texel_quads ? limits.maxTexelBufferElements : 0;
  info.min_texel_buffer_offset_alignment = limits.minTexelBufferOffsetAlignment;
  VkFormatProperties half_quads{};
  vkGetPhysicalDeviceFormatProperties(device, VK_FORMAT_R16G16B16A16_SFLOAT, &half_quads);
  info.float16_texels = half_quads.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT;
  VkPhysicalDevice16BitStorageFeatures storage16{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &storage16};
  if (basic.apiVersion >= VK_API_VERSION_1_1) vkGetPhysicalDeviceFeatures2(device, &features);
  info.float16_storage = storage16.storageBuffer16BitAccess == VK_TRUE;
  info.non_coherent_atom_size = limits.nonCoherentAtomSize;
  const bool timestamps =
      limits.timestampComputeAndGraphics || compute_queue_has_timestamps(device);
  info.timestamp_period_ns = timestamps ? limits.timestampPeriod : 0.0f;
  info.push_descriptors = has_extension(device, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  info.cooperative_matrix = cooperative_shape(instance, device, basic.apiVersion);

  VkPhysicalDeviceMemoryProperties memory{};
  vkGetPhysicalDeviceMemoryProperties(device, &memory);
  for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h)
    info.heaps.push_back({memory.memoryHeaps[h].size,
                          (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0});
  return info;
}

std::vector<DeviceInfo> list_devices() {
  Instance instance(/*validation=*/false);
  std::vector<DeviceInfo> devices;
  const auto handles = instance.physical_devices();
  for (std::uint32_t i = 0; i < handles.size(); ++i)
    devices.push_back(query_device_info(instance.handle(), handles[i], i));
  return devices;
}

std::size_t select_device(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  if (devices.empty())
    throw DeviceUnavailable(
        "no Vulkan device found; install a driver (Debian package mesa-vulkan-drivers provides "
        "the lavapipe CPU device)");
  if (selector.empty()) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < devices.size(); ++i)
      if (type_rank(devices[i].type) < type_rank(devices[best].type)) best = i;
    return best;
  }
  const bool numeric = std::all_of(selector.begin(), selector.end(),
                                   [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
  if (numeric) {
    // Strictly: an index past size_t (99999999999999999999) matches no device, like any other.
    std::size_t index = 0;
    const auto [end, error] =
        std::from_chars(selector.data(), selector.data() + selector.size(), index);
    if (error == std::errc() && end == selector.data() + selector.size() && index < devices.size())
      return index;
  } else {
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (lower(devices[i].name).find(lower(selector)) != std::string::npos) return i;
  }
  std::string names;
  for (const auto& d : devices) names += detail::concat("\n  ", d.index, ": ", d.name);
  throw DeviceUnavailable(detail::concat("OANET_DEVICE=", selector,
                                         " matches no Vulkan device; use an index or a part of "
                                         "a name from this list:",
                                         names));
}

}  // namespace oanet::rt
