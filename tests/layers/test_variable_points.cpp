// One VulkanBackend driven through batches of changing N (training crops every batch to its own N):
// every training step and eval forward equals, bit for bit, the same operation on a fresh backend
// built for that shape alone from the same state; the device memory stops growing once the
// largest shape has been seen, and a shape seen again records no graph.
//
// Configuration: the small model of test_model.cpp with two side channels (so the packed side
// input is exercised), B = 2 (and one B = 1 batch), N ∈ {150, 123, 110, 97}: none a multiple of
// the workgroup sizes. Bit-identical comparisons: both backends run the same kernels with the
// same push constants on maps packed the same way, so any difference is a layout error.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "layers/vulkan_backend.h"
#include "tests/layers/random_model.h"
#include "tests/layers/same_forward.h"
#include "tests/support/random_batch.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

constexpr std::int64_t kSideChannels = 2;

ModelConfig model_config() { return small_model_config(static_cast<int>(kSideChannels)); }

LossConfig geometry_on() {
  LossConfig loss;
  loss.loss_essential_init_iter = 0;
  return loss;
}

struct Op {
  bool train;
  std::int64_t batch, points;
};

void expect_same_step(const StepReport& a, const StepReport& b, const std::string& what) {
  EXPECT_EQ(a.loss_total, b.loss_total) << what;
  EXPECT_EQ(a.skipped, b.skipped) << what;
  ASSERT_EQ(a.stages.size(), b.stages.size()) << what;
  for (std::size_t s = 0; s < a.stages.size(); ++s) {
    EXPECT_EQ(a.stages[s].classif, b.stages[s].classif) << what << ", stage " << s;
    EXPECT_EQ(a.stages[s].geo, b.stages[s].geo) << what << ", stage " << s;
    EXPECT_EQ(a.stages[s].l2, b.stages[s].l2) << what << ", stage " << s;
  }
}

void expect_same_state(layers::VulkanBackend& a, layers::VulkanBackend& b,
                       const std::string& what) {
  const ModelState<float> sa = a.state(), sb = b.state();
  EXPECT_EQ(sa.parameters, sb.parameters) << what;
  EXPECT_EQ(sa.buffers, sb.buffers) << what;  // running statistics
  EXPECT_EQ(sa.num_batches_tracked, sb.num_batches_tracked) << what;
  const AdamState aa = a.adam_state(), ab = b.adam_state();
  EXPECT_EQ(aa.m, ab.m) << what;
  EXPECT_EQ(aa.v, ab.v) << what;
  EXPECT_EQ(aa.step, ab.step) << what;
  EXPECT_EQ(a.gradients(), b.gradients()) << what;
}

// Training steps and eval forwards interleaved over shapes that shrink, grow past the capacity
// (the network is rebuilt), come back, and change B: each equals a fresh backend's.
TEST_F(VulkanTest, ChangingShapesMatchFreshBackends) {
  const ModelConfig config = model_config();
  layers::VulkanBackend gpu(config, ctx());
  gpu.set_state(random_model(config, 21).state());
  gpu.set_adam_state({});
  const LossConfig loss = geometry_on();
  const std::vector<Op> ops{{true, 2, 97},   {false, 2, 150}, {true, 2, 150}, {false, 2, 97},
                            {true, 2, 123},  {false, 2, 123}, {true, 1, 110}, {true, 2, 97},
                            {false, 2, 150}, {true, 2, 150}};
  std::uint32_t seed = 900;
  for (std::size_t i = 0; i < ops.size(); ++i) {
    const Op& op = ops[i];
    const std::string what = std::string(op.train ? "train" : "eval") + " step " +
                             std::to_string(i) + " at " + std::to_string(op.batch) + "×" +
                             std::to_string(op.points);
    const Batch batch = random_batch(op.batch, op.points, kSideChannels, seed += 10);
    layers::VulkanBackend fresh(config, ctx());
    fresh.set_state(gpu.state());
    fresh.set_adam_state(gpu.adam_state());
    if (op.train) {
      const StepReport a = gpu.train_step(batch, std::int64_t(i), loss, AdamConfig{});
      const StepReport b = fresh.train_step(batch, std::int64_t(i), loss, AdamConfig{});
      expect_same_step(a, b, what);
      expect_same_state(gpu, fresh, what);
    } else {
      expect_same_forward(gpu.forward(batch, false), fresh.forward(batch, false), what);
    }
    // The stored module outputs are the packed maps of this shape.
    const auto b = static_cast<std::uint32_t>(op.batch), n = static_cast<std::uint32_t>(op.points);
    for (const char* module : {"conv1", "down1", "up1", "output"}) {
      EXPECT_EQ(gpu.network(b, n).activation(0, module), fresh.network(b, n).activation(0, module))
          << what << ", " << module;
    }
  }
}

// Once the largest shape has been seen, smaller ones allocate nothing; a shape seen again records
// nothing; a larger shape rebuilds the network once, freeing the old one. Prints the host time of
// a training step that records its shape's graph against one that replays it.
TEST_F(VulkanTest, ChangingShapesAllocateOnceAndRecordOncePerShape) {
  using Clock = std::chrono::steady_clock;
  const ModelConfig config = model_config();
  layers::VulkanBackend gpu(config, ctx());
  gpu.set_state(random_model(config, 22).state());
  gpu.set_adam_state({});
  const LossConfig loss = geometry_on();
  std::uint32_t seed = 1900;
  std::int64_t step = 0;
  auto train = [&](std::int64_t points) {
    const Batch batch = random_batch(2, points, kSideChannels, seed += 10);
    const auto start = Clock::now();
    gpu.train_step(batch, step++, loss, AdamConfig{});
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  };
  auto eval = [&](std::int64_t points) {
    gpu.forward(random_batch(2, points, kSideChannels, seed += 10), false);
  };

  train(150);
  const std::uint64_t bytes = gpu.device_bytes();
  const rt::AllocatorStats before = ctx().memory_stats();
  for (std::int64_t n : {97, 123}) {  // new, smaller shapes: graphs recorded, nothing allocated
    train(n);
    eval(n);
  }
  const std::size_t recorded = gpu.graphs_recorded();
  for (int round = 0; round < 2; ++round) {  // every shape again: replayed
    for (std::int64_t n : {150, 97, 123}) {
      train(n);
      eval(n);
    }
  }
  const rt::AllocatorStats after = ctx().memory_stats();
  EXPECT_EQ(gpu.device_bytes(), bytes);
  EXPECT_EQ(after.allocated_bytes, before.allocated_bytes);
  EXPECT_EQ(after.live_buffers, before.live_buffers);
  EXPECT_EQ(after.blocks, before.blocks);
  EXPECT_EQ(gpu.graphs_recorded(), recorded + 1) << "only 150's eval graph is new";
  EXPECT_EQ(gpu.network(2, 97).train_step_submits(), std::size_t(config.stages() + 1));

  // A larger N rebuilds the buffers once (the old ones freed) and drops the recorded graphs.
  train(170);
  EXPECT_GT(gpu.device_bytes(), bytes);
  EXPECT_EQ(ctx().memory_stats().allocated_bytes - before.allocated_bytes,
            gpu.device_bytes() - bytes);
  const std::size_t rebuilt = gpu.graphs_recorded();
  train(97);
  EXPECT_EQ(gpu.graphs_recorded(), rebuilt + 1);

  // Host time of a training step at a new shape (recording its graph) against one replaying it.
  std::vector<double> record_ms, replay_ms;
  const std::vector<std::int64_t> shapes{101, 103, 107, 109, 113};
  for (std::int64_t n : shapes) {
    record_ms.push_back(train(n));
    replay_ms.push_back(train(n));
  }
  EXPECT_EQ(ctx().memory_stats().allocated_bytes - before.allocated_bytes,
            gpu.device_bytes() - bytes);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("[ timing   ] training step, B 2, N 101..113 (C %d, K %d, depth %d): %.1f ms "
              "recording its shape's graph, %.1f ms replaying it next (medians of 5 shapes)\n",
              config.net_channels, config.clusters, config.net_depth, median(record_ms),
              median(replay_ms));
}

}  // namespace
}  // namespace oanet::test
