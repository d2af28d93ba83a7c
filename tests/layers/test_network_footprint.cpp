// The footprint of a Vulkan network is known before allocation (layers/network_footprint.h): it
// equals what the network then holds, and a shape beyond the device's limits fails before anything
// is allocated, naming N, the batch, the size and the limit. The limit is lowered through the
// runtime's test hook (ContextOptions::max_storage_buffer_range), so small shapes exercise it.
#include <gtest/gtest.h>

#include <string>

#include "layers/network_footprint.h"
#include "layers/vulkan_backend.h"
#include "tests/layers/random_model.h"
#include "tests/support/expect_error.h"
#include "tests/support/random_batch.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

class NetworkFootprintTest : public VulkanTest {};

constexpr layers::Precision kFast = layers::Precision::kFast;

TEST_F(NetworkFootprintTest, EqualsWhatTheNetworkAllocates) {
  // The fast mode has no norm-chain output scratch (its convolutions apply the chain); the half
  // mode's stored maps take half the bytes.
  for (layers::Precision precision :
       {layers::Precision::kFast, layers::Precision::kExact, layers::Precision::kHalf}) {
    if (!layers::precision_unsupported(precision, ctx().device()).empty()) continue;
    layers::NetworkOptions options;
    options.precision = precision;
    for (int side : {0, 2}) {
      const ModelConfig config = small_model_config(side);
      for (auto [b, n] : {std::pair{2u, 300u}, std::pair{3u, 37u}, std::pair{1u, 5u}}) {
        layers::VulkanBackend gpu(config, ctx(), options);  // fresh: a network keeps its capacity
        const std::uint64_t actual = gpu.network(b, n).device_bytes();
        const std::uint64_t estimate =
            layers::network_footprint(config, b, n, precision).device_bytes;
        // The allocator rounds each of the network's (< 600) buffers up to its alignment (< 256
        // bytes); nothing else may differ.
        constexpr std::uint64_t kRounding = 600 * 256;
        const std::string what =
            detail::concat(b, "×", n, " side ", side, " ", layers::precision_name(precision));
        EXPECT_LE(estimate, actual) << what;
        EXPECT_LE(actual - estimate, kRounding)
            << what << ": estimate " << estimate << ", actual " << actual;
      }
    }
  }
}

TEST_F(NetworkFootprintTest, TheLargestBufferIsThePoolingMapsOrTheConcatenation) {
  ModelConfig config;  // published defaults: C 128, K 500
  const layers::NetworkFootprint f = layers::network_footprint(config, 1, 200000, kFast);
  EXPECT_EQ(f.largest_buffer_bytes, 400000000u) << f.largest_buffer;  // the 400 MB binding
  EXPECT_NE(f.largest_buffer.find("B·K·N"), std::string::npos) << f.largest_buffer;
}

TEST_F(NetworkFootprintTest, EachLimitIsCheckedAndNamed) {
  const ModelConfig config = small_model_config();  // C 16: the largest map is B·2C·N floats
  rt::DeviceInfo device = ctx().device();
  device.max_storage_buffer_range = 64 << 10;  // 2·32·256 floats fit, 2·32·257 do not
  EXPECT_NO_THROW(layers::check_network_fits(config, 2, 256, kFast, device, 1ull << 40));
  expect_error_naming(
      [&] { layers::check_network_fits(config, 2, 300, kFast, device, 1ull << 40); },
      {"N = 300", "batch size 2", "maxStorageBufferRange", "65536", "N up to 256 fits"});
  device.max_storage_buffer_range = 1u << 31;
  device.max_memory_allocation_bytes = 64 << 10;
  expect_error_naming(
      [&] { layers::check_network_fits(config, 2, 300, kFast, device, 1ull << 40); },
      {"N = 300", "maxMemoryAllocationSize", "N up to 256 fits"});
  device.max_memory_allocation_bytes = 1ull << 40;
  const std::uint64_t need = layers::network_footprint(config, 2, 300, kFast).device_bytes;
  expect_error_naming([&] { layers::check_network_fits(config, 2, 300, kFast, device, need - 1); },
                      {"N = 300", "MiB of device memory", "available"});
  EXPECT_NO_THROW(layers::check_network_fits(config, 2, 300, kFast, device, need));
}

// Through the runtime's test hook: the backend refuses the shape before it allocates anything.
TEST_F(NetworkFootprintTest, AShapeBeyondTheBindingLimitFailsBeforeAnyAllocation) {
  rt::ContextOptions options = rt::ContextOptions::from_environment();
  options.validation = true;
  options.echo_validation = false;
  options.max_storage_buffer_range = 64 << 10;
  rt::Context small(options);
  ASSERT_EQ(small.device().max_storage_buffer_range, 64u << 10);
  const ModelConfig config = small_model_config();
  layers::VulkanBackend gpu(config, small);
  gpu.set_state(random_model(config, 3).state());
  const rt::AllocatorStats before = small.memory_stats();
  try {
    gpu.forward(random_batch(2, 300, 0, 2), false);
    ADD_FAILURE() << "a 2×300 batch ran with 64 KiB bindings";
  } catch (const ShapeTooLarge& e) {
    EXPECT_NE(std::string(e.what()).find("N = 300"), std::string::npos) << e.what();
  }
  EXPECT_EQ(small.memory_stats().allocated_bytes, before.allocated_bytes);
  EXPECT_EQ(small.memory_stats().blocks, before.blocks);
  expect_no_validation_messages(small);
}

}  // namespace
}  // namespace oanet::test
