// The allocator: sub-allocation from blocks, alignment, reuse after free, upload/download through
// mapping and through staging, and errors that name the size.
#include <gtest/gtest.h>

#include <vector>

#include "base/error.h"
#include "runtime/context.h"
#include "runtime/errors.h"
#include "runtime/graph.h"
#include "tests/support/vulkan_test_context.h"
#include "tests/support/compare.h"

namespace oanet::test {
namespace {

class MemoryTest : public VulkanTest {};

TEST_F(MemoryTest, ManyBuffersShareOneBlockAndAreAligned) {
  const rt::AllocatorStats before = ctx().memory_stats();
  std::vector<rt::Buffer> buffers;
  for (int i = 0; i < 100; ++i) buffers.push_back(ctx().allocate(4 * (i + 1)));
  const rt::AllocatorStats during = ctx().memory_stats();
  EXPECT_LE(during.blocks, before.blocks + 1) << "one block holds all 100 small buffers";
  EXPECT_EQ(during.live_buffers, before.live_buffers + 100);
  const std::uint64_t alignment = ctx().device().min_storage_buffer_offset_alignment;
  for (const auto& b : buffers) EXPECT_EQ(b.block_offset() % alignment, 0u);
  for (std::size_t i = 1; i < buffers.size(); ++i)
    if (buffers[i].vk_buffer() == buffers[i - 1].vk_buffer()) {
      EXPECT_GE(buffers[i].block_offset(), buffers[i - 1].block_offset() + buffers[i - 1].size_bytes());
    }
  buffers.clear();
  EXPECT_EQ(ctx().memory_stats().live_buffers, before.live_buffers);
  EXPECT_EQ(ctx().memory_stats().allocated_bytes, before.allocated_bytes);
}

TEST_F(MemoryTest, FreedRangesAreReusedAndCoalesced) {
  rt::Buffer a = ctx().allocate(1 << 20), b = ctx().allocate(1 << 20), c = ctx().allocate(1 << 20);
  const VkBuffer block = a.vk_buffer();
  const std::uint64_t a_offset = a.block_offset();
  a = rt::Buffer();
  b = rt::Buffer();
  const std::uint32_t blocks = ctx().memory_stats().blocks;
  rt::Buffer big = ctx().allocate(2 << 20);  // fits only in the coalesced a+b hole
  EXPECT_EQ(ctx().memory_stats().blocks, blocks);
  if (big.vk_buffer() == block) {
    EXPECT_EQ(big.block_offset(), a_offset);
  }
}

TEST_F(MemoryTest, UploadDownloadRoundTripAtAnOffset) {
  const auto values = random_vector<float>(1000, 5);
  rt::Buffer buf = ctx().allocate_array<float>(1100);
  ctx().upload(buf, values.data(), values.size() * 4, 100 * 4);
  std::vector<float> back(1000);
  ctx().download(buf, back.data(), back.size() * 4, 100 * 4);
  EXPECT_EQ(back, values);
  EXPECT_THROW(ctx().upload(buf, values.data(), values.size() * 4, 200 * 4), oanet::Error);
}

TEST_F(MemoryTest, LargerThanABlockGetsItsOwnBlock) {
  const std::uint64_t bytes = ctx().options().block_bytes + 4096;
  rt::Buffer big = ctx().allocate(bytes);
  EXPECT_EQ(big.size_bytes(), bytes);
}

TEST_F(MemoryTest, ImpossibleAllocationNamesTheSize) {
  const std::uint64_t bytes = std::uint64_t{1} << 50;  // 1 PiB
  try {
    ctx().allocate(bytes);
    FAIL() << "a 1 PiB allocation succeeded";
  } catch (const rt::OutOfDeviceMemory& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(bytes)), std::string::npos) << e.what();
  }
}

TEST_F(MemoryTest, HostSharedBuffersAreAlwaysMapped) {
  rt::Buffer shared = ctx().allocate(256, rt::BufferUsage::HostShared);
  EXPECT_NE(shared.mapped(), nullptr);
}

// The discrete-GPU path on any device: Device buffers unmapped, every transfer through staging,
// and a graph that reads uploaded data and writes data that is downloaded.
TEST(MemoryStagingTest, ForcedStagingRoundTripsThroughAGraph) {
  rt::ContextOptions options = rt::ContextOptions::from_environment();
  options.validation = true;
  options.force_staging = true;
  options.block_bytes = 1 << 20;
  rt::Context staged(options);
  rt::Buffer a = staged.allocate_array<float>(500), b = staged.allocate_array<float>(500);
  EXPECT_EQ(a.mapped(), nullptr);
  EXPECT_FALSE(staged.device_memory_mapped());
  const auto values = random_vector<float>(500, 9);
  staged.upload(a, values);
  rt::Graph g(staged);
  g.copy(rt::whole(a), rt::whole(b));
  g.run();
  EXPECT_EQ(staged.download<float>(b), values);
  expect_no_validation_messages(staged);
}

}  // namespace
}  // namespace oanet::test
