// The Vulkan API as the runtime uses it: the headers without prototypes, and one function pointer per
// core entry point, filled from libvulkan.so.1 by load_vulkan(). Include this instead of
// <vulkan/vulkan.h> everywhere in runtime/; nothing outside runtime/ needs Vulkan types.
#pragma once
#ifndef VK_NO_PROTOTYPES
#define VK_NO_PROTOTYPES
#endif
#include <vulkan/vulkan.h>

// Every core entry point the runtime calls. Extension entry points (push descriptors, debug utils)
// are looked up per instance/device where they are used.
// (kept as a table by hand: clang-format would fold the X() list)
// clang-format off
#define OANET_VULKAN_FUNCTIONS(X)                                                              \
  X(vkCreateInstance) X(vkEnumerateInstanceLayerProperties)                                    \
  X(vkEnumerateInstanceExtensionProperties) X(vkEnumerateInstanceVersion) X(vkDestroyInstance) \
  X(vkEnumeratePhysicalDevices) X(vkGetPhysicalDeviceProperties)                               \
  X(vkGetPhysicalDeviceProperties2) X(vkGetPhysicalDeviceFeatures2)                            \
  X(vkGetPhysicalDeviceMemoryProperties)                                                       \
  X(vkGetPhysicalDeviceQueueFamilyProperties) X(vkEnumerateDeviceExtensionProperties)          \
  X(vkGetPhysicalDeviceFormatProperties) X(vkCreateBufferView) X(vkDestroyBufferView)           \
  X(vkCreateDevice) X(vkGetDeviceProcAddr) X(vkDestroyDevice) X(vkGetDeviceQueue)              \
  X(vkQueueSubmit) X(vkDeviceWaitIdle) X(vkAllocateMemory) X(vkFreeMemory) X(vkMapMemory)      \
  X(vkUnmapMemory) X(vkFlushMappedMemoryRanges) X(vkInvalidateMappedMemoryRanges)              \
  X(vkCreateBuffer) X(vkDestroyBuffer) X(vkGetBufferMemoryRequirements) X(vkBindBufferMemory)  \
  X(vkCreateShaderModule) X(vkDestroyShaderModule) X(vkCreateDescriptorSetLayout)              \
  X(vkDestroyDescriptorSetLayout) X(vkCreatePipelineLayout) X(vkDestroyPipelineLayout)         \
  X(vkCreateComputePipelines) X(vkDestroyPipeline) X(vkCreateDescriptorPool)                   \
  X(vkDestroyDescriptorPool) X(vkAllocateDescriptorSets) X(vkUpdateDescriptorSets)             \
  X(vkCreateCommandPool) X(vkDestroyCommandPool) X(vkAllocateCommandBuffers)                   \
  X(vkFreeCommandBuffers) X(vkBeginCommandBuffer) X(vkEndCommandBuffer) X(vkResetCommandBuffer) \
  X(vkCmdBindPipeline) X(vkCmdBindDescriptorSets) X(vkCmdPushConstants) X(vkCmdDispatch)       \
  X(vkCmdPipelineBarrier) X(vkCmdCopyBuffer) X(vkCmdFillBuffer) X(vkCmdWriteTimestamp)         \
  X(vkCmdResetQueryPool) X(vkCreateQueryPool) X(vkDestroyQueryPool) X(vkGetQueryPoolResults)   \
  X(vkCreateFence) X(vkDestroyFence) X(vkWaitForFences) X(vkResetFences)
// clang-format on

#define OANET_DECLARE_VULKAN_FUNCTION(name) extern PFN_##name name;
extern PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr;
OANET_VULKAN_FUNCTIONS(OANET_DECLARE_VULKAN_FUNCTION)
#undef OANET_DECLARE_VULKAN_FUNCTION

namespace oanet::rt {

// Opens libvulkan.so.1 once per process and fills the function pointers above. Throws
// DeviceUnavailable naming the Debian package (libvulkan1) when the loader is missing.
void load_vulkan();

}  // namespace oanet::rt
