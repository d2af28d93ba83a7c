// layers/precision.h: the one table of precision names (both backends', both ways, and what a
// name the backend does not run says: float on Vulkan says to use exact), the element of the
// stored maps in each mode, and which devices run the half mode (a device lacking either float16
// need is refused, naming it and what it lacks; the Vulkan backend refuses it too).
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "base/error.h"
#include "layers/precision.h"
#include "layers/vulkan_backend.h"
#include "tests/layers/random_model.h"
#include "tests/support/random_batch.h"
#include "tests/support/vulkan_test_context.h"

namespace oanet::test {
namespace {

using layers::Precision;

TEST(Precision, NamesRoundTripAndMapElements) {
  for (Precision p : {Precision::kFast, Precision::kExact, Precision::kHalf})
    EXPECT_EQ(layers::parse_precision(layers::precision_name(p)), p);
  EXPECT_FALSE(layers::parse_precision("float").has_value());  // the CPU reference's
  EXPECT_EQ(layers::map_element(Precision::kHalf), rt::Element::kFloat16);
  EXPECT_EQ(layers::map_element(Precision::kFast), rt::Element::kFloat32);
  EXPECT_EQ(layers::map_element(Precision::kExact), rt::Element::kFloat32);
}

TEST(Precision, OneTableNamesBothBackends) {
  using Names = std::vector<std::string>;
  EXPECT_EQ(layers::precision_choices(), (Names{"fast", "exact", "half", "float", "double"}));
  EXPECT_EQ(layers::precision_choices(layers::PrecisionsOf::kVulkan),
            (Names{"fast", "exact", "half"}));
  EXPECT_EQ(layers::precision_choices(layers::PrecisionsOf::kCpu),
            (Names{"fast", "float", "double"}));
  for (const std::string& name : layers::precision_choices(layers::PrecisionsOf::kVulkan))
    EXPECT_EQ(layers::precision_name(layers::vulkan_precision(name)), name);
  for (const std::string& name : layers::precision_choices(layers::PrecisionsOf::kCpu))
    EXPECT_EQ(layers::precision_name(layers::cpu_precision(name)), name);
  EXPECT_EQ(layers::vulkan_precision(""), Precision::kFast);
  EXPECT_EQ(layers::vulkan_precision("", Precision::kExact), Precision::kExact);
  EXPECT_EQ(layers::cpu_precision(""), layers::CpuPrecision::kFast);
}

// |f| throws PrecisionUnsupported, an OptionError on "precision", whose message has |part|.
void expect_refused(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no PrecisionUnsupported for " << part;
  } catch (const layers::PrecisionUnsupported& e) {
    EXPECT_EQ(e.field(), "precision");
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

// float names the CPU reference's arithmetic only: on Vulkan it is an error saying to use exact.
TEST(Precision, ANameTheBackendDoesNotRunSaysWhatToUse) {
  expect_refused([] { layers::vulkan_precision("float"); }, "on Vulkan use exact");
  expect_refused([] { layers::vulkan_precision("double"); }, "fast, exact and half");
  expect_refused([] { layers::vulkan_precision("quarter"); }, "'quarter' is no precision");
  expect_refused([] { layers::cpu_precision("half"); }, "the CPU runs fast, float and double");
  expect_refused([] { layers::cpu_precision("exact"); }, "exact does not run on the CPU");
  expect_refused([] { layers::cpu_precision("quarter"); }, "'quarter' is no precision");
}

TEST(Precision, HalfNeedsFloat16StorageAndTexels) {
  rt::DeviceInfo d;
  d.name = "a device";
  d.max_texel_buffer_elements = 1 << 20;
  d.float16_storage = true;
  d.float16_texels = true;
  EXPECT_EQ(layers::precision_unsupported(Precision::kHalf, d), "");
  EXPECT_NO_THROW(layers::check_precision_runs(Precision::kHalf, d));
  d.float16_storage = false;
  EXPECT_THROW(layers::check_precision_runs(Precision::kHalf, d), layers::PrecisionUnsupported);
  const std::string no_storage = layers::precision_unsupported(Precision::kHalf, d);
  EXPECT_NE(no_storage.find("a device lacks storageBuffer16BitAccess"), std::string::npos)
      << no_storage;
  d.float16_texels = false;
  EXPECT_NE(layers::precision_unsupported(Precision::kHalf, d)
                .find("storageBuffer16BitAccess and RGBA16F uniform texel buffers"),
            std::string::npos);
  for (Precision p : {Precision::kFast, Precision::kExact})
    EXPECT_EQ(layers::precision_unsupported(p, d), "");  // float32 modes need neither
}

class PrecisionOnDevice : public VulkanTest {};

// The backend checks the device itself, whoever builds it (the CLI maps the error to exit 2).
TEST_F(PrecisionOnDevice, TheBackendRefusesHalfWhereTheDeviceLacksIt) {
  const ModelConfig config = small_model_config(0);
  layers::NetworkOptions options;
  options.precision = Precision::kHalf;
  if (!ctx().device().supports_float16()) {
    EXPECT_THROW(layers::VulkanBackend(config, ctx(), options), layers::PrecisionUnsupported);
    return;
  }
  layers::VulkanBackend backend(config, ctx(), options);
  EXPECT_NO_THROW(backend.network(1, 16));
}

// A float16 map past 65504 becomes infinite, and so do the logits: the forward says so, naming the
// stage, the point, the pair and the remedy, instead of returning them. Here the first conv's
// weights are scaled by 10⁶, which the fast mode carries (its InstanceNorm removes the scale).
TEST_F(PrecisionOnDevice, AnOverflowingFloat16MapIsAnErrorNamingThePair) {
  if (!ctx().device().supports_float16()) GTEST_SKIP() << ctx().device().float16_missing();
  const ModelConfig config = small_model_config(0);
  RandomModel model = random_model(config, 3);
  const TensorSpec* conv1 = model.tables.parameters.find("weights_init.conv1.weight");
  ASSERT_NE(conv1, nullptr);
  for (std::size_t i = 0; i < conv1->size; ++i) model.parameters[conv1->offset + i] *= 1e6;
  const Batch batch = random_batch(2, 64, 0, 11);
  for (Precision p : {Precision::kFast, Precision::kHalf}) {
    SCOPED_TRACE(layers::precision_name(p));
    layers::NetworkOptions options;
    options.precision = p;
    layers::VulkanBackend backend(config, ctx(), options);
    backend.set_state(model.state());
    if (p == Precision::kFast) {
      EXPECT_NO_THROW(backend.forward(batch, false));
      continue;
    }
    try {
      backend.forward(batch, false);
      ADD_FAILURE() << "no error for an overflowing float16 map";
    } catch (const oanet::Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("stage 0 logit "), std::string::npos) << what;
      EXPECT_NE(what.find(" of pair "), std::string::npos) << what;
      EXPECT_NE(what.find("float16 map overflowed"), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace oanet::test
