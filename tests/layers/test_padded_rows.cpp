// A forward graph's point maps with rows padded to whole quads (NetworkOptions::pad_rows, the
// default; layers/vulkan_network.h) against the same forward over packed rows, the layout of a
// training step and of every forward before 2026-12-25: the same logits, E, module outputs and
// running statistics, bit for bit, in every precision, eval and training mode, for N that are
// and are not multiples of 4 and B = 1 and 2; and with padded rows every N runs the same
// pipelines, where packed rows of N not a multiple of 4 need pipelines of their own (on lavapipe a
// pipeline is an LLVM compile, 0.1–0.2 s each: what `oanet colmap-verify` paid once per run for
// the other alignment class, docs/colmap.md).
//
// Configuration: the small model of test_model.cpp with two side channels.
#include <gtest/gtest.h>

#include "layers/vulkan_backend.h"
#include "tests/layers/random_model.h"
#include "tests/layers/same_forward.h"
#include "tests/support/random_batch.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

constexpr std::int64_t kSideChannels = 2;

layers::NetworkOptions options(layers::Precision precision, bool pad_rows) {
  layers::NetworkOptions o;
  o.precision = precision;
  o.pad_rows = pad_rows;
  return o;
}

TEST_F(VulkanTest, PaddedRowsForwardEqualsPackedRows) {
  const ModelConfig config = small_model_config(static_cast<int>(kSideChannels));
  const RandomModel model = random_model(config, 41);
  struct Shape {
    std::int64_t batch, points;
  };
  const std::vector<Shape> shapes{{2, 150}, {1, 97}, {2, 123}, {1, 101}, {2, 100}};
  for (layers::Precision precision :
       {layers::Precision::kFast, layers::Precision::kExact, layers::Precision::kHalf}) {
    if (!layers::precision_unsupported(precision, ctx().device()).empty()) continue;
    layers::VulkanBackend padded(config, ctx(), options(precision, true));
    layers::VulkanBackend packed(config, ctx(), options(precision, false));
    for (layers::VulkanBackend* backend : {&padded, &packed}) backend->set_state(model.state());
    std::uint32_t seed = 600;
    for (const Shape& shape : shapes) {
      for (bool training : {false, true}) {
        const std::string what = layers::precision_name(precision) +
                                 (training ? " training" : " eval") + " forward at " +
                                 std::to_string(shape.batch) + "×" + std::to_string(shape.points);
        const Batch batch = random_batch(shape.batch, shape.points, kSideChannels, seed += 10);
        expect_same_forward(padded.forward(batch, training), packed.forward(batch, training), what);
        const auto b = static_cast<std::uint32_t>(shape.batch);
        const auto n = static_cast<std::uint32_t>(shape.points);
        for (int stage = 0; stage < config.stages(); ++stage)
          for (const char* module : {"conv1", "l1_1", "down1", "l2", "up1", "l1_2", "output"})
            EXPECT_EQ(padded.network(b, n).activation(stage, module),
                      packed.network(b, n).activation(stage, module))
                << what << ", stage " << stage << " " << module;
        EXPECT_EQ(padded.state().buffers, packed.state().buffers) << what << ": running statistics";
      }
    }
  }
}

TEST(PaddedRows, EveryNRunsTheSamePipelines) {
  std::string why;
  if (!vulkan_context_if_any(why)) GTEST_SKIP() << "no Vulkan device: " << why;
  // A context of its own, so that no other test's pipelines are in its cache.
  rt::ContextOptions validated = rt::ContextOptions::from_environment();
  validated.validation = true;
  validated.echo_validation = false;
  rt::Context context(validated);
  const ModelConfig config = small_model_config(static_cast<int>(kSideChannels));
  const RandomModel model = random_model(config, 42);
  layers::VulkanBackend gpu(config, context, options(layers::Precision::kFast, true));
  gpu.set_state(model.state());
  std::uint32_t seed = 700;
  gpu.forward(random_batch(1, 100, kSideChannels, seed), false);  // every pipeline of a forward
  const std::size_t pipelines = context.pipelines().size();
  const std::size_t graphs = gpu.graphs_recorded();
  for (std::int64_t n : {97, 98, 99, 77, 3}) {
    gpu.forward(random_batch(1, n, kSideChannels, seed += 10), false);
    EXPECT_EQ(context.pipelines().size(), pipelines) << "N = " << n;
  }
  EXPECT_EQ(gpu.graphs_recorded(), graphs + 5) << "one graph per new N";
  // Packed rows of an N not a multiple of 4 take the element modules: pipelines of their own.
  layers::VulkanBackend packed(config, context, options(layers::Precision::kFast, false));
  packed.set_state(model.state());
  packed.forward(random_batch(1, 97, kSideChannels, seed), false);
  EXPECT_GT(context.pipelines().size(), pipelines);
  expect_no_validation_messages(context);
}

}  // namespace
}  // namespace oanet::test
