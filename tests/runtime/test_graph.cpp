// Command graphs: dispatch, replay with fresh data, hazard barriers, host steps, and a missing
// barrier caught by synchronization validation.
#include <gtest/gtest.h>

#include <vector>

#include "runtime/graph.h"
#include "tests/runtime/vulkan_test_context.h"

namespace oanet::test {
namespace {

using rt::ShaderId;

struct FillPush {
  std::uint32_t n;
  float value;
};

constexpr std::uint32_t kLocal = 64;

void record_fill(rt::Graph& g, const rt::Buffer& y, std::uint32_t n, float value) {
  g.dispatch({ShaderId::fill_constant, {kLocal, 1, 1}}, {rt::writes(y)}, FillPush{n, value},
             {rt::groups_for(n, kLocal)});
}

class GraphTest : public VulkanTest {};

TEST_F(GraphTest, FillDispatchWritesEveryElementAndNoMore) {
  const std::uint32_t n = 1000;  // not a multiple of the local size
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

}  // namespace
}  // namespace oanet::test
