#include "runtime/context.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "runtime/errors.h"

namespace oanet::rt {
namespace {

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

std::uint32_t compute_queue_family(VkPhysicalDevice physical, const std::string& device_name) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  for (std::uint32_t i = 0; i < count; ++i)
    if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) return i;
  throw DeviceUnavailable(detail::concat("Vulkan device ", device_name,
                                         " has no compute queue; pick another with OANET_DEVICE"));
}

}  // namespace

ContextOptions ContextOptions::from_environment() {
  ContextOptions options;
  options.validation = env("OANET_VALIDATION") == "1";
  options.echo_validation = options.validation;
  options.device = env("OANET_DEVICE");
  options.fault = env("OANET_FAULT");
  options.memory_trace = env("OANET_MEMORY_TRACE") == "1";
  return options;
}

Context::Context(ContextOptions options)
    : options_(std::move(options)), instance_(options_.validation), faults_(options_.fault) {
  instance_.validation_log().set_echo(options_.echo_validation);
  if (options_.validation && !instance_.validation_active())
    std::fprintf(stderr, "note: validation asked but VK_LAYER_KHRONOS_validation is not installed "
                         "(Debian package vulkan-validationlayers); running without it\n");
  const auto physical = instance_.physical_devices();
  std::vector<DeviceInfo> infos;
  for (std::uint32_t i = 0; i < physical.size(); ++i)
    infos.push_back(query_device_info(instance_.handle(), physical[i], i));
  const std::size_t chosen = select_device(infos, options_.device);
  physical_ = physical[chosen];
  info_ = infos[chosen];
  if (options_.max_storage_buffer_range)
    info_.max_storage_buffer_range =
        std::min(info_.max_storage_buffer_range, options_.max_storage_buffer_range);
  OANET_CHECK(info_.api_version >= VK_API_VERSION_1_1, "Vulkan device ", info_.name, " supports only ",
              api_version_string(info_.api_version), "; the runtime needs Vulkan 1.1");
  create_device();
  AllocatorOptions alloc;
  alloc.block_bytes = options_.block_bytes;
  alloc.force_staging = options_.force_staging;
  alloc.trace = options_.memory_trace;
  allocator_ = std::make_unique<MemoryAllocator>(physical_, device_, info_, alloc, &faults_);
  pipelines_ = std::make_unique<PipelineCache>(device_, info_, push_descriptor_ != nullptr);
}

void Context::create_device() {
  queue_family_ = compute_queue_family(physical_, info_.name);
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = queue_family_;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  const bool push = info_.push_descriptors && !options_.disable_push_descriptors;
  std::vector<const char*> extensions;
  if (push) extensions.push_back(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  // Float16 storage (ranges of float16 elements) wherever the device has it.
  VkPhysicalDevice16BitStorageFeatures storage16{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
  storage16.storageBuffer16BitAccess = info_.float16_storage ? VK_TRUE : VK_FALSE;
  // The cooperative matmul's extension and features (DeviceInfo::cooperative_matrix).
  DeviceInfo::CooperativeFeatures cooperative;
  if (info_.supports_cooperative_matrix()) {
    cooperative.enable_all();
    extensions.push_back(VK_NV_COOPERATIVE_MATRIX_EXTENSION_NAME);
    storage16.pNext = cooperative.head();
  }
  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &storage16};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue;
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  vk_check(vkCreateDevice(physical_, &info, nullptr, &device_), "vkCreateDevice");
  vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
  if (push)
    push_descriptor_ = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
        vkGetDeviceProcAddr(device_, "vkCmdPushDescriptorSetKHR"));

  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = queue_family_;
  vk_check(vkCreateCommandPool(device_, &pool, nullptr, &command_pool_), "vkCreateCommandPool");
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  vk_check(vkCreateFence(device_, &fence, nullptr, &fence_), "vkCreateFence");
}

Context::~Context() {
  if (device_ == VK_NULL_HANDLE) return;
  vkDeviceWaitIdle(device_);
  pipelines_.reset();
  allocator_.reset();
  vkDestroyFence(device_, fence_, nullptr);
  vkDestroyCommandPool(device_, command_pool_, nullptr);
  vkDestroyDevice(device_, nullptr);
}

Buffer Context::allocate(std::uint64_t bytes, BufferUsage usage) {
  return allocator_->allocate(bytes, usage);
}

VkCommandBuffer Context::allocate_command_buffer() {
  VkCommandBufferAllocateInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  info.commandPool = command_pool_;
  info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  info.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  vk_check(vkAllocateCommandBuffers(device_, &info, &cmd), "vkAllocateCommandBuffers");
  return cmd;
}

void Context::free_command_buffer(VkCommandBuffer cmd) {
  vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
}

void Context::submit_and_wait(VkCommandBuffer cmd) {
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  // A lost device stays lost: refuse to run anything more rather than hand out stale results.
  if (lost_) throw DeviceLost(detail::concat("Vulkan device ", info_.name, " was lost earlier"));
  const FaultKind fault = faults_.on_submission();
  if (fault == FaultKind::SubmitFailed)
    throw VulkanError(detail::concat("vkQueueSubmit failed with VK_ERROR_OUT_OF_HOST_MEMORY (",
                                     faults_.describe(), ")"));
  try {
    vk_check(vkQueueSubmit(queue_, 1, &submit, fence_), "vkQueueSubmit");
    vk_check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  } catch (const DeviceLost&) {
    lost_ = true;
    throw;
  }
  vk_check(vkResetFences(device_, 1, &fence_), "vkResetFences");
  // The injected loss happens after the work really finished, so the device is idle and every
  // handle can be destroyed cleanly while the error unwinds.
  if (fault == FaultKind::DeviceLost) {
    lost_ = true;
    throw DeviceLost(detail::concat("vkWaitForFences failed with VK_ERROR_DEVICE_LOST on ",
                                    info_.name, " (", faults_.describe(), ")"));
  }
}

void Context::copy_through_staging(const Buffer& device_buffer, std::uint64_t offset,
                                   const Buffer& staging, std::uint64_t bytes, bool to_device) {
  VkCommandBuffer cmd = allocate_command_buffer();
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vk_check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
  // Order the copy after all earlier device work on these buffers, and the host read after it.
  VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  before.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT |
                         VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT;
  before.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0, nullptr, 0, nullptr);
  VkBufferCopy region{};
  region.size = bytes;
  if (to_device) {
    region.srcOffset = staging.block_offset();
    region.dstOffset = device_buffer.block_offset() + offset;
    vkCmdCopyBuffer(cmd, staging.vk_buffer(), device_buffer.vk_buffer(), 1, &region);
  } else {
    region.srcOffset = device_buffer.block_offset() + offset;
    region.dstOffset = staging.block_offset();
    vkCmdCopyBuffer(cmd, device_buffer.vk_buffer(), staging.vk_buffer(), 1, &region);
  }
  VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  after.dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_SHADER_READ_BIT |
                        VK_ACCESS_SHADER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                       &after, 0, nullptr, 0, nullptr);
  vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
  submit_and_wait(cmd);
  free_command_buffer(cmd);
}

void Context::upload(const Buffer& dst, const void* data, std::uint64_t bytes, std::uint64_t offset) {
  OANET_CHECK(offset + bytes <= dst.size_bytes(), "upload of ", bytes, " bytes at offset ", offset,
              " overruns a buffer of ", dst.size_bytes(), " bytes");
  if (bytes == 0) return;
  if (dst.mapped()) {
    std::memcpy(static_cast<char*>(dst.mapped()) + offset, data, bytes);
    return;  // coherent memory: the next submission sees the write
  }
  Buffer staging = allocate(bytes, BufferUsage::HostShared);
  std::memcpy(staging.mapped(), data, bytes);
  copy_through_staging(dst, offset, staging, bytes, /*to_device=*/true);
}

void Context::download(const Buffer& src, void* data, std::uint64_t bytes, std::uint64_t offset) {
  OANET_CHECK(offset + bytes <= src.size_bytes(), "download of ", bytes, " bytes at offset ", offset,
              " overruns a buffer of ", src.size_bytes(), " bytes");
  if (bytes == 0) return;
  if (src.mapped()) {
    // Graph::run ends each segment with a barrier that makes device writes visible to the host.
    std::memcpy(data, static_cast<const char*>(src.mapped()) + offset, bytes);
    return;
  }
  Buffer staging = allocate(bytes, BufferUsage::HostShared);
  copy_through_staging(src, offset, staging, bytes, /*to_device=*/false);
  std::memcpy(data, staging.mapped(), bytes);
}

}  // namespace oanet::rt
