// The kernels that ship: this binary links the libraries of the oanet tool and none of the
// test-only variants (shaders/variants.txt, marked testing), so it sees the tables as the product
// does: the emulated cooperative matmul is absent, and the network's kernels (linked through
// layers/) are named as shaders::module_name composes their features.
#include <gtest/gtest.h>

#include <string>

#include "base/error.h"
#include "net_kernels.h"
#include "runtime/kernel.h"
#include "runtime/matmul.h"
#include "runtime/matmul_cooperative.h"
#include "runtime_kernels.h"

namespace oanet {
namespace {

using rt::Feature;

TEST(ShippedKernels, TheEmulatedCooperativeMatmulIsForTestsOnly) {
  for (const Feature affine : {Feature::bias, Feature::affine_relu}) {
    const rt::Features emulated{Feature::bias, affine, Feature::emulated};
    EXPECT_EQ(shaders::find_module(shaders::runtime::matmul_cooperative, emulated), nullptr)
        << shaders::module_name(shaders::runtime::matmul_cooperative, emulated);
    const rt::Features nvidia{Feature::bias, affine, Feature::nvidia};
    EXPECT_NE(shaders::find_module(shaders::runtime::matmul_cooperative, nvidia), nullptr)
        << shaders::module_name(shaders::runtime::matmul_cooperative, nvidia);
  }
  rt::DeviceInfo device;  // any device: the modules are missing whatever it has
  device.name = "a device";
  device.max_workgroup_invocations = device.max_workgroup_size[0] = 1024;
  device.max_shared_memory_bytes = 1 << 16;
  try {
    rt::check_cooperative(rt::Cooperative::kEmulated, device);
    FAIL() << "the emulated cooperative matmul was accepted";
  } catch (const oanet::Error& e) {
    EXPECT_NE(std::string(e.what()).find("test binaries only"), std::string::npos) << e.what();
  }
}

TEST(ShippedKernels, NetworkKernelsAreNamedByTheirFeatures) {
  const shaders::Kernel* kernels[] = {&shaders::net::transpose_blocks_forward,
                                      &shaders::net::norm_affine_forward,
                                      &shaders::net::concat_forward, &shaders::net::adam_step};
  for (const shaders::Kernel* k : kernels)
    for (const shaders::Variant& v : k->variants)
      EXPECT_EQ(shaders::module_name(*k, v.features), v.module->name);
  EXPECT_EQ(shaders::net::transpose_blocks_forward.variants.size(), 3u);  // plain, texel, float16
  EXPECT_EQ(std::string(rt::shader_module(shaders::net::concat_forward, {Feature::float16}).name),
            "concat_forward_float16");
  EXPECT_THROW(rt::shader_module(shaders::net::adam_step, {Feature::texel}), oanet::Error);
}

}  // namespace
}  // namespace oanet
