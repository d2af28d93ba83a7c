// Command graphs: dispatch, replay with fresh data, hazard barriers, host steps, and a missing
// barrier caught by synchronization validation.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "base/error.h"
#include "runtime/graph.h"
#include "runtime/hazard_tracker.h"
#include "runtime/matmul.h"
#include "runtime/peak_fma.h"
#include "runtime_kernels.h"
#include "tests/support/vulkan_test_context.h"
#include "tests/support/compare.h"

namespace oanet::test {
namespace {


// The graph is exercised with the runtime's own kernels: shaders/runtime/peak_fma.comp (one
// binding, an 8-byte push block) for dispatch checks, fills and copies for hazards, and the matmul.
struct PeakFmaPush {
  std::uint32_t iterations;
  float seed;
};

constexpr std::uint32_t kLocal = 64;

rt::KernelSpec peak_fma_kernel(std::uint32_t local = kLocal) {
  return {rt::shader_module(oanet::shaders::runtime::peak_fma), {local, 1, 1}};
}

// Every word of the first n floats of |y| = |value|.
void record_fill(rt::Graph& g, const rt::Buffer& y, std::uint32_t n, float value) {
  std::uint32_t word;
  std::memcpy(&word, &value, sizeof word);
  g.fill(rt::float_range(y, 0, n), word);
}

class GraphTest : public VulkanTest {};

TEST_F(GraphTest, FillWritesEveryElementAndNoMore) {
  const std::uint32_t n = 1000;
  rt::Buffer y = ctx().allocate_array<float>(n + 8);
  ctx().upload(y, std::vector<float>(n + 8, -1.0f));
  rt::Graph g(ctx());
  record_fill(g, y, n, 2.5f);
  g.run();
  const auto out = ctx().download<float>(y);
  for (std::uint32_t i = 0; i < n; ++i) ASSERT_EQ(out[i], 2.5f) << i;
  for (std::uint32_t i = n; i < n + 8; ++i) ASSERT_EQ(out[i], -1.0f) << i;
}

TEST_F(GraphTest, DependentNodesGetOneBarrierIndependentOnesNone) {
  const std::uint32_t n = 256;
  rt::Buffer a = ctx().allocate_array<float>(n), b = ctx().allocate_array<float>(n);
  rt::Graph independent(ctx());
  record_fill(independent, a, n, 1.0f);
  record_fill(independent, b, n, 2.0f);
  independent.run();
  EXPECT_EQ(independent.hazard_barrier_count(), 0u);

  rt::Graph dependent(ctx());
  record_fill(dependent, a, n, 3.0f);
  dependent.copy(rt::whole(a), rt::whole(b));  // RAW on a
  dependent.run();
  EXPECT_EQ(dependent.hazard_barrier_count(), 1u);
  EXPECT_EQ(ctx().download<float>(b), std::vector<float>(n, 3.0f));
}

TEST_F(GraphTest, MissingBarrierIsReportedBySynchronizationValidation) {
  if (!ctx().validation_active()) GTEST_SKIP() << "vulkan-validationlayers is not installed";
  const std::uint32_t n = 256;
  rt::Buffer a = ctx().allocate_array<float>(n), b = ctx().allocate_array<float>(n);
  rt::GraphOptions unsafe;
  unsafe.emit_barriers = false;  // the RAW hazard below goes unsynchronized on purpose
  rt::Graph g(ctx(), unsafe);
  record_fill(g, a, n, 3.0f);
  g.copy(rt::whole(a), rt::whole(b));
  g.run();
  const auto messages = ctx().validation_log().take();  // taken: they are this test's subject
  bool hazard = false;
  for (const auto& m : messages) hazard = hazard || m.find("SYNC-HAZARD") != std::string::npos;
  EXPECT_TRUE(hazard) << messages.size() << " messages, none a SYNC-HAZARD";
}

// x = 1·ones + x (a 1×1·1×n matmul with beta 1), applied |times| times in place: only correct if
// each dispatch waits for the last. |ones| holds at least n ones.
void record_increments(rt::Graph& g, const rt::Buffer& x, const rt::Buffer& ones, std::uint32_t n,
                       int times) {
  rt::MatmulOp op;
  op.m = 1;
  op.k = 1;
  op.n = n;
  op.beta = 1.0f;
  for (int i = 0; i < times; ++i)
    rt::record_matmul(g, op, rt::float_range(ones, 0, 1), rt::whole(ones), rt::whole(x));
}

TEST_F(GraphTest, DependentDispatchesRunInOrder) {
  const std::uint32_t n = 4099;
  rt::Buffer x = ctx().allocate_array<float>(n), ones = ctx().allocate_array<float>(n);
  ctx().upload(ones, std::vector<float>(n, 1.0f));
  ctx().upload(x, std::vector<float>(n, 0.0f));
  rt::Graph g(ctx());
  record_increments(g, x, ones, n, 20);
  g.run();
  EXPECT_EQ(g.hazard_barrier_count(), 19u);  // one before each dependent dispatch
  EXPECT_EQ(ctx().download<float>(x), std::vector<float>(n, 20.0f));
}

TEST_F(GraphTest, ReplayWithFreshInputsGivesFreshResults) {
  // y = W·x + bias, then z = y (a copy node): recorded once, replayed with three different inputs.
  const std::uint32_t c_out = 19, c_in = 23, points = 157;
  const auto w = random_vector<float>(c_out * c_in, 1), bias = random_vector<float>(c_out, 2);
  rt::Buffer w_buf = ctx().allocate_array<float>(w.size()), b_buf = ctx().allocate_array<float>(c_out);
  rt::Buffer x_buf = ctx().allocate_array<float>(c_in * points);
  rt::Buffer y_buf = ctx().allocate_array<float>(c_out * points);
  rt::Buffer z_buf = ctx().allocate_array<float>(c_out * points);
  ctx().upload(w_buf, w);
  ctx().upload(b_buf, bias);
  rt::Graph g(ctx());
  rt::MatmulOp op;
  op.m = c_out;
  op.k = c_in;
  op.n = points;
  const rt::BufferRange bias_range = rt::whole(b_buf);
  op.epilogue.bias = &bias_range;
  rt::record_matmul(g, op, rt::whole(w_buf), rt::whole(x_buf), rt::whole(y_buf));
  g.copy(rt::whole(y_buf), rt::whole(z_buf));
  for (std::uint32_t replay = 0; replay < 3; ++replay) {
    const auto x = random_vector<float>(c_in * points, 100 + replay);
    ctx().upload(x_buf, x);
    g.run();
    std::vector<double> expected(c_out * points);
    for (std::uint32_t m = 0; m < c_out; ++m)
      for (std::uint32_t p = 0; p < points; ++p) {
        double acc = bias[m];
        for (std::uint32_t k = 0; k < c_in; ++k) acc += double(w[m * c_in + k]) * x[k * points + p];
        expected[m * points + p] = acc;
      }
    // float32 dot products of 23 terms: 1e-5 relative to max|z| (see test_matmul.cpp).
    EXPECT_LE(relative_error(ctx().download<float>(z_buf), expected), 1e-5) << "replay " << replay;
  }
  EXPECT_EQ(g.segment_count(), 1u);
}

TEST_F(GraphTest, HostStepRunsBetweenSegmentsOnEveryReplay) {
  // Segment 1 copies v into h; the host step writes h2 = 10·h; segment 2 copies h2 into out.
  const std::uint32_t n = 64;
  rt::Buffer h = ctx().allocate_array<float>(n, rt::BufferUsage::HostShared);
  rt::Buffer h2 = ctx().allocate_array<float>(n, rt::BufferUsage::HostShared);
  rt::Buffer out = ctx().allocate_array<float>(n);
  rt::Buffer value = ctx().allocate_array<float>(n, rt::BufferUsage::HostShared);
  int steps = 0;
  rt::Graph g(ctx());
  // h = value (value changes per replay on the host, like a fresh input)
  g.copy(rt::whole(value), rt::whole(h));
  g.host_step(
      [&] {
        const float* in = static_cast<const float*>(h.mapped());
        float* result = static_cast<float*>(h2.mapped());
        for (std::uint32_t i = 0; i < n; ++i) result[i] = 10.0f * in[i];
        ++steps;
      },
      {rt::reads(h), rt::writes(h2)}, "times ten");
  g.copy(rt::whole(h2), rt::whole(out));
  EXPECT_EQ(g.segment_count(), 2u);
  for (int replay = 1; replay <= 3; ++replay) {
    ctx().upload(value, std::vector<float>(n, float(replay)));
    g.run();
    EXPECT_EQ(ctx().download<float>(out), std::vector<float>(n, 10.0f * replay));
  }
  EXPECT_EQ(steps, 3);
}

TEST_F(GraphTest, BuffersMayBeMovedAfterRecording) {
  const std::uint32_t n = 128;
  std::vector<rt::Buffer> buffers;
  buffers.push_back(ctx().allocate_array<float>(n));
  rt::Graph g(ctx());
  record_fill(g, buffers[0], n, 7.0f);
  for (int i = 0; i < 16; ++i) buffers.push_back(ctx().allocate_array<float>(n));  // reallocates
  g.run();
  EXPECT_EQ(ctx().download<float>(buffers[0]), std::vector<float>(n, 7.0f));
}

TEST_F(GraphTest, HostStepOnADeviceBufferIsAnError) {
  rt::Buffer device_only = ctx().allocate(64);
  rt::Graph g(ctx());
  EXPECT_THROW(g.host_step([] {}, {rt::reads(device_only)}), oanet::Error);
}

TEST_F(GraphTest, WrongBindingCountOrOversizedPushIsAnError) {
  rt::Buffer y = ctx().allocate(64);
  rt::Graph g(ctx());
  EXPECT_THROW(g.dispatch(peak_fma_kernel(), {rt::writes(y), rt::reads(y)}, PeakFmaPush{1, 0.0f},
                          {1}),
               oanet::Error);
  struct Huge {
    std::uint32_t words[40];
  };
  EXPECT_THROW(g.dispatch(peak_fma_kernel(), {rt::writes(y)}, Huge{}, {1}), oanet::Error);
  EXPECT_THROW(g.dispatch(peak_fma_kernel(100000), {rt::writes(y)}, PeakFmaPush{1, 0.0f}, {1}),
               oanet::Error);
}

// A texel binding (the matmul*_texel modules' operands) is read-only, and its view covers its
// range rounded up to whole quads: a write to the rest of the last quad needs a barrier, which
// synchronization validation would report missing.
TEST_F(GraphTest, TexelBindingsAreReadOnlyAndTrackedOnWholeQuads) {
  if (ctx().device().max_texel_buffer_elements == 0)
    GTEST_SKIP() << ctx().device().name << " cannot read RGBA32F uniform texel buffers";
  rt::Buffer a = ctx().allocate_array<float>(8), b = ctx().allocate_array<float>(8),
             c = ctx().allocate_array<float>(8);
  const rt::KernelSpec texel_matmul(
      rt::shader_module(oanet::shaders::runtime::matmul, {rt::Feature::texel}), {1, 1, 1});
  rt::MatmulPush push{};
  rt::Graph refused(ctx());
  EXPECT_THROW(refused.dispatch(texel_matmul, {rt::writes(a), rt::reads(b), rt::writes(c)}, push,
                                {1}),
               oanet::Error);

  rt::MatmulConfig texels{8, 1, 16, 8, 0, true};
  rt::Graph g(ctx());
  // op(A) 1×5: A's range is 5 floats, its view the 8 floats of two quads.
  rt::record_matmul(g, rt::matmul_op(1, 5, 1), rt::float_range(a, 0, 5), rt::whole(b),
                    rt::float_range(c, 0, 1), &texels);
  g.fill(rt::float_range(a, 5, 3), 0);  // inside the view's last quad, outside the range
  g.run();
  EXPECT_EQ(g.hazard_barrier_count(), 1u);
}

// A storage binding takes ranges of the element type its shader declares (read from the SPIR-V):
// float16 bits read as floats, or floats written as float16, are refused when recorded.
TEST_F(GraphTest, StorageBindingsTakeTheirDeclaredElementOnly) {
  rt::Buffer y = ctx().allocate(64);
  rt::Graph g(ctx());
  const rt::BufferRange half = rt::element_range(y, rt::Element::kFloat16, 0, 32);
  EXPECT_THROW(g.dispatch(peak_fma_kernel(), {rt::writes(half)}, PeakFmaPush{1, 0.0f}, {1}),
               oanet::Error);
  const rt::KernelSpec half_c(
      rt::shader_module(oanet::shaders::runtime::matmul,
                        {rt::Feature::bias, rt::Feature::float16, rt::Feature::texel}),
      {8, 1, 1},
                              {1, 1, 0, 0, 0, 0, 0, 0, 0});
  rt::Buffer a = ctx().allocate_array<float>(8);
  const std::vector<rt::Binding> floats_to_half = {rt::reads(a), rt::reads(a), rt::writes(y),
                                                   rt::reads(a)};
  if (ctx().device().supports_float16()) {
    EXPECT_THROW(g.dispatch(half_c, floats_to_half, rt::MatmulPush{}, {1}), oanet::Error);
  }
  EXPECT_NO_THROW(g.dispatch(peak_fma_kernel(), {rt::writes(y)}, PeakFmaPush{1, 0.0f}, {1}));
}

TEST_F(GraphTest, PipelinesAreCreatedOncePerSpecialization) {
  rt::Buffer y = ctx().allocate_array<float>(256);
  rt::Graph first(ctx());
  rt::record_peak_fma(first, y, kLocal, 4, 1, 1.0f);
  const std::size_t pipelines = ctx().pipelines().size();
  rt::Graph second(ctx());
  rt::record_peak_fma(second, y, kLocal, 4, 2, 2.0f);  // same shader and constants, other push
  rt::record_peak_fma(second, y, kLocal, 2, 3, 3.0f);
  EXPECT_EQ(ctx().pipelines().size(), pipelines);
  rt::record_peak_fma(second, y, kLocal / 2, 8, 1, 4.0f);
  EXPECT_EQ(ctx().pipelines().size(), pipelines + 1);  // another local size: another pipeline
}

TEST_F(GraphTest, BindingLargerThanMaxStorageBufferRangeIsRefused) {
  const std::uint64_t limit = ctx().device().max_storage_buffer_range;
  if (limit >= (std::uint64_t{1} << 31)) GTEST_SKIP() << "limit " << limit << " too large to test";
  rt::Buffer big = ctx().allocate(limit + 16);  // never touched: no pages are committed
  rt::Graph g(ctx());
  EXPECT_THROW(rt::record_peak_fma(g, big, kLocal, 1, 1, 0.0f), oanet::Error);
  EXPECT_NO_THROW(g.dispatch(peak_fma_kernel(), {rt::writes(rt::range(big, 0, limit))},
                             PeakFmaPush{1, 0.0f}, {1}));
}

TEST_F(GraphTest, ProfileGivesOneTimingPerNode) {
  const std::uint32_t n = 1 << 16;
  rt::Buffer a = ctx().allocate_array<float>(n), b = ctx().allocate_array<float>(n);
  rt::GraphOptions options;
  options.profile = true;
  rt::Graph g(ctx(), options);
  rt::record_peak_fma(g, a, kLocal, n / kLocal, 1, 1.0f);
  g.copy(rt::whole(a), rt::whole(b), "copy a to b");
  g.run();
  if (!g.profiling()) GTEST_SKIP() << "device has no compute timestamps";
  const auto timings = g.timings();
  ASSERT_EQ(timings.size(), 2u);
  EXPECT_EQ(timings[0].label, "peak_fma");
  EXPECT_EQ(timings[1].label, "copy a to b");
  for (const auto& t : timings) EXPECT_GE(t.milliseconds, 0.0);
}

// A profile over several runs: each node's median (the upper one of an even count), whatever
// the order of the runs; runs of different graphs are refused.
TEST(MedianTimingsTest, EachNodesMedianOverTheRuns) {
  using T = std::vector<rt::NodeTiming>;
  const std::vector<T> runs = {{{"a", 1.0}, {"b", 9.0}},
                               {{"a", 7.0}, {"b", 2.0}},
                               {{"a", 3.0}, {"b", 4.0}}};
  const T medians = rt::median_timings(runs);
  ASSERT_EQ(medians.size(), 2u);
  EXPECT_EQ(medians[0].label, "a");
  EXPECT_EQ(medians[0].milliseconds, 3.0);
  EXPECT_EQ(medians[1].label, "b");
  EXPECT_EQ(medians[1].milliseconds, 4.0);
  EXPECT_EQ(rt::median_timings({runs[0], runs[1]})[0].milliseconds, 7.0);
  EXPECT_TRUE(rt::median_timings({}).empty());
  EXPECT_THROW(rt::median_timings({runs[0], T{{"a", 1.0}}}), oanet::Error);
  EXPECT_THROW(rt::median_timings({runs[0], T{{"a", 1.0}, {"c", 1.0}}}), oanet::Error);
}

// Pooled descriptor sets instead of push descriptors, with more dispatches than one pool holds.
TEST(GraphFallbackTest, PooledDescriptorSetsWhenPushDescriptorsAreOff) {
  rt::ContextOptions options = rt::ContextOptions::from_environment();
  options.validation = true;
  options.disable_push_descriptors = true;
  rt::Context pooled(options);
  EXPECT_FALSE(pooled.uses_push_descriptors());
  const std::uint32_t n = 300;
  rt::Buffer x = pooled.allocate_array<float>(n), ones = pooled.allocate_array<float>(n);
  pooled.upload(ones, std::vector<float>(n, 1.0f));
  pooled.upload(x, std::vector<float>(n, 0.0f));
  rt::Graph g(pooled);
  record_increments(g, x, ones, n, 70);  // > 64 sets: a second pool is chained
  g.run();
  g.run();
  EXPECT_EQ(pooled.download<float>(x), std::vector<float>(n, 140.0f));
  expect_no_validation_messages(pooled);
}

TEST(HazardTrackerTest, BarrierOnlyForRawWarWawOnOverlappingBytes) {
  const VkBuffer buffer = reinterpret_cast<VkBuffer>(std::uintptr_t{0x10});
  const VkBuffer other = reinterpret_cast<VkBuffer>(std::uintptr_t{0x20});
  auto access = [](VkBuffer b, std::uint64_t begin, std::uint64_t end, bool write) {
    return rt::RangeAccess{b, begin, end, write};
  };
  rt::HazardTracker t;
  t.record({access(buffer, 0, 100, true)});
  EXPECT_TRUE(t.needs_barrier({access(buffer, 50, 60, false)}));    // RAW
  EXPECT_TRUE(t.needs_barrier({access(buffer, 99, 200, true)}));    // WAW
  EXPECT_FALSE(t.needs_barrier({access(buffer, 100, 200, true)}));  // disjoint bytes
  EXPECT_FALSE(t.needs_barrier({access(other, 0, 100, true)}));     // another buffer
  t.clear();
  t.record({access(buffer, 0, 100, false)});
  EXPECT_FALSE(t.needs_barrier({access(buffer, 0, 100, false)}));  // RAR
  EXPECT_TRUE(t.needs_barrier({access(buffer, 10, 20, true)}));    // WAR
}

}  // namespace
}  // namespace oanet::test
